"""Fuzzy inference engine and the paper's supervisory rule bases."""

from afstik.fuzzy.inference import TNORMS, FuzzySystem
from afstik.fuzzy.membership import (
    GAIN_LABELS,
    INPUT_LABELS,
    MAGNITUDE_LABELS,
    TriangularPartition,
)
from afstik.fuzzy.rulebases import RULE_TABLES, TABLE1, TABLE2, TABLE3, RuleTable
from afstik.fuzzy.supervisor import KD_MODES, RULE_BASES, FuzzySupervisor

__all__ = [
    "FuzzySystem",
    "TNORMS",
    "TriangularPartition",
    "GAIN_LABELS",
    "INPUT_LABELS",
    "MAGNITUDE_LABELS",
    "RuleTable",
    "RULE_TABLES",
    "TABLE1",
    "TABLE2",
    "TABLE3",
    "FuzzySupervisor",
    "RULE_BASES",
    "KD_MODES",
]
