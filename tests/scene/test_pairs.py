"""Self-collision pairs: the joints' rule, the SRDF's exemptions, and bad SRDF files."""

import doctest

import pytest

from afstik.errors import FileError, InputError
from afstik.scene import pairs as pairs_mod
from afstik.scene.pairs import default_srdf, self_pairs, srdf_exemptions

pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def panda():
    from afstik.kinematics.urdf import load_robot
    from afstik.scene.body import panda_spheres

    robot = load_robot("panda")
    return robot, panda_spheres(robot)


def test_docstring_examples():
    failures, attempted = doctest.testmod(pairs_mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0 and attempted > 0


def test_no_pair_on_one_body_on_adjacent_links_or_exempted_by_the_srdf(panda):
    robot, spheres = panda
    model = robot.model
    exempt = srdf_exemptions(default_srdf(robot))
    pairs = self_pairs(robot, spheres)
    for a, b in zip(pairs.a, pairs.b, strict=True):
        fa, fb = spheres.frames[a], spheres.frames[b]
        ja = model.frames[model.getFrameId(fa)].parentJoint
        jb = model.frames[model.getFrameId(fb)].parentJoint
        assert ja != jb and model.parents[ja] != jb and model.parents[jb] != ja
        assert frozenset((fa, fb)) not in exempt
    # without the SRDF only the joints' rule: more pairs, the SRDF's among them
    every = self_pairs(robot, spheres, srdf=None)
    assert len(every) > len(pairs)
    assert {("panda_link3", "panda_link5")} <= set(every.links) - set(pairs.links)


def test_an_srdf_of_your_own(panda, tmp_path):
    robot, spheres = panda
    srdf = tmp_path / "mine.srdf"
    srdf.write_text('<robot name="p"><disable_collisions link1="panda_link1" '
                    'link2="panda_link5" reason="Never"/></robot>')  # fmt: skip
    mine = self_pairs(robot, spheres, srdf=srdf)
    assert ("panda_link1", "panda_link5") not in mine.links
    assert ("panda_link3", "panda_link5") in mine.links


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<robot", "not valid SRDF XML"),
        ('<robot><disable_collisions link1="a"/></robot>', "without link1 and link2"),
    ],
)
def test_a_bad_srdf_is_refused_in_one_line(tmp_path, text, message):
    path = tmp_path / "bad.srdf"
    path.write_text(text)
    with pytest.raises(FileError, match=message) as err:
        srdf_exemptions(path)
    assert "\n" not in str(err.value)
    with pytest.raises(InputError, match="an existing SRDF file"):
        srdf_exemptions(tmp_path / "missing.srdf")
