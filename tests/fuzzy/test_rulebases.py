import numpy as np

from afstik.fuzzy import GAIN_LABELS, TABLE1, TABLE2, TABLE3


def test_table1_formula():
    """NOTES.md: consequent 3 + |i_e| - |i_edot| with labels numbered -3..3."""
    c = TABLE1.consequents
    for i_edot in range(-3, 4):
        for i_e in range(-3, 4):
            assert c[i_edot + 3, i_e + 3] == 3 + abs(i_e) - abs(i_edot)


def test_table2_is_the_quadrant_of_table1():
    c2, c1 = TABLE2.consequents, TABLE1.consequents
    for j_edot in range(4):
        for j_e in range(4):
            assert c2[j_edot, j_e] == 3 + j_e - j_edot == c1[j_edot + 3, j_e + 3]


def test_table3_identity():
    assert TABLE3.consequents.tolist() == list(range(7))


def test_rule_counts():
    assert (TABLE1.n_rules, TABLE2.n_rules, TABLE3.n_rules) == (49, 16, 7)


def test_table1_mirror_symmetry():
    c = TABLE1.consequents
    assert np.array_equal(c, c[::-1, :]) and np.array_equal(c, c[:, ::-1])


def test_markdown_rendering_is_as_printed():
    md = TABLE1.to_markdown().splitlines()
    assert md[0].startswith("| e_dot \\ e | NL")
    assert md[2] == "| NL | M | L | VL | VVL | VL | L | M |"
    md2 = TABLE2.to_markdown().splitlines()
    assert md2[2] == "| PL | VVL | VL | L | M |"
    assert all(lab in TABLE3.to_markdown() for lab in GAIN_LABELS)
