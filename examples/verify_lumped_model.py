"""A model-verification test to copy into your own pytest suite.

It checks gearvib's lumped model of a spur pair against gearvib's own 3-D FE model of the same
scene: the verdict of the comparison (every lumped mode in the band paired by weighted MAC and
within the paper's +/-3 %), and the mode that transmission error excites most.

Run it with the module on the path, from the build tree or an install:
    PYTHONPATH=build/python python3 -m pytest examples/verify_lumped_model.py
"""
import pathlib

import gearvib

SCENE = pathlib.Path(__file__).resolve().parents[1] / "scenes" / "n1_spur_pair.toml"


def test_lumped_model_agrees_with_the_fe_model():
    scene = gearvib.read_scene(str(SCENE))
    run = gearvib.compare(scene)
    assert run.passed, run.summary
    assert not run.not_checked, "a lumped mode in the band was left unjudged"

    # The mode that stores the largest share of its strain energy in the mesh: the one
    # transmission error excites most. Lumped modes are numbered from 1, rigid ones counted.
    classes = gearvib.modes(scene).classification
    mesh_mode = max(run.pairs, key=lambda p: classes[p["lumped_mode"] - 1]["mesh_energy_share"][0])
    assert classes[mesh_mode["lumped_mode"] - 1]["mesh_energy_share"][0] > 0.5
    assert mesh_mode["fe_mode"] > 0, "the mesh mode has no FE partner"
    assert abs(mesh_mode["delta"]) < 0.03, (mesh_mode["lumped_hz"], mesh_mode["fe_hz"])
    assert mesh_mode["weighted_mac"] > 0.9
