"""The Python module's lumped model against the gearvib program: the same numbers to the last
digit, the same errors, and views instead of copies."""
import csv
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import gearvib
from conftest import ROOT, SCENES

N1 = ROOT / "scenes" / "n1_spur_pair.toml"
N3 = ROOT / "scenes" / "n3_trihelical.toml"


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


@pytest.mark.parametrize("scene", SCENES, ids=[s.stem for s in SCENES])
def test_modes_equal_the_programs_json_to_the_last_digit(scene, run, tmp_path):
    out = tmp_path / "modes.json"
    status, _, err = run("modes", scene, "--json", out, "-q")
    assert status == 0, err
    cli = json.loads(out.read_text())
    m = gearvib.modes(gearvib.read_scene(str(scene)))
    assert m.to_dict() == cli
    # the arrays themselves, not only their JSON: every value bit for bit
    assert m.frequencies_hz.tolist() == cli["frequencies_hz"]
    assert m.labels == cli["coordinates"]
    assert m.n_rigid == cli["rigid_body_modes"]
    assert m.status == cli["status"]
    assert m.shapes.T.tolist() == cli["shapes"]
    assert [c["dominant"] for c in m.classification] == [c["dominant"] for c in cli["modes"]]


def test_the_issues_one_liner_prints_the_sixth_frequency():
    # python3 -c "import gearvib; print(gearvib.modes(gearvib.read_scene('scenes/n3_trihelical.toml')).frequencies_hz[5])"
    r = subprocess.run([sys.executable, "-c", "import gearvib; print(gearvib.modes(gearvib.read_scene("
                        "'scenes/n3_trihelical.toml')).frequencies_hz[5])"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("83.75"), r.stdout


def test_arrays_are_views_of_the_result_not_copies():
    m = gearvib.modes(gearvib.read_scene(str(N3)))
    for a in (m.frequencies_hz, m.shapes, m.eigenvalues):
        assert not a.flags["OWNDATA"] and a.base is not None
        assert not a.flags["WRITEABLE"]
    # two reads are the same memory
    assert m.shapes.__array_interface__["data"][0] == m.shapes.__array_interface__["data"][0]
    assert m.shapes.shape == (len(m.labels), len(m))
    assert m.full_shapes.shape == (len(m.full_labels), len(m))


def test_keys_set_by_path_as_the_programs_set_flag(run, tmp_path):
    out = tmp_path / "r.csv"
    args = ["--from", 200, "--to", 4000, "--points", 300, "--axis", "excitation", "--unit-error", "--damping", 0.03]
    status, _, err = run("response", N3, *args, "--set", "mesh[2].transmission_error.phase=90", "--set", "rotation=-1",
                         "--output", "force:1", "--output", "force:3", "--csv", out, "-q")
    assert status == 0, err
    header, table = read_csv(out)
    scene = gearvib.read_scene(str(N3))
    scene.set("mesh[2].transmission_error.phase", 90).set("rotation", -1)
    r = gearvib.response(scene, from_hz=200, to_hz=4000, points=300, axis="excitation", unit_error=True, damping=0.03,
                         outputs=["force:1", "force:3"])
    assert r.x_hz.tolist() == table[:, 0].tolist()
    assert r.magnitude.tolist() == table[:, 1:].T.tolist()
    assert r.outputs == ["force:1", "force:3"]
    # the change took: the unchanged scene answers otherwise
    r0 = gearvib.response(gearvib.read_scene(str(N3)), from_hz=200, to_hz=4000, points=300, axis="excitation",
                          unit_error=True, damping=0.03, outputs=["force:1", "force:3"])
    assert np.max(np.abs(r0.magnitude - r.magnitude)) > 1e-3 * np.max(r.magnitude)
    scene["mesh[1].stiffness"] = 1e8
    assert gearvib.modes(scene).frequencies_hz[-1] < gearvib.modes(gearvib.read_scene(str(N3))).frequencies_hz[-1]


def test_response_reaches_the_modes_with_mesh_strain_energy_unless_told_otherwise():
    scene = gearvib.read_scene(str(N1))
    r = gearvib.response(scene)
    assert r.x_hz[-1] == 8100.0
    assert r.not_reached == []
    narrow = gearvib.response(scene, to_hz=5000)
    assert [m["mode"] for m in narrow.not_reached] == [14]
    assert abs(narrow.not_reached[0]["mesh_share"] - 0.88) < 0.005


def test_sweep_equals_the_programs_table(run, tmp_path):
    out = tmp_path / "s.csv"
    status, _, err = run("sweep", N3, "--set", "mesh[3].position_angle=0:180:30", "--measure", "frequencies",
                         "--measure", "peak_force:1", "--band", "1000:2000", "--band-step", 10, "--unit-error",
                         "--damping", 0.02, "--csv", out, "-q")
    assert status == 0, err
    header, table = read_csv(out)
    seen = []
    s = gearvib.sweep(gearvib.read_scene(str(N3)), {"mesh[3].position_angle": "0:180:30"}, ["frequencies", "peak_force:1"],
                      band=(1000, 2000), band_step=10, unit_error=True, damping=0.02,
                      progress=lambda done, total: seen.append((done, total)))
    assert s.columns == header
    assert s.table.tolist() == table.tolist()
    assert seen and seen[-1] == (7, 7)
    assert s.kernel in ("x86-64", "avx2+fma", "avx512")
    assert s.not_reached and all(m["hz"] < 1000 or m["hz"] > 2000 for m in s.not_reached)
    # values as a sequence give the same table
    s2 = gearvib.sweep(gearvib.read_scene(str(N3)), [("mesh[3].position_angle", np.arange(0.0, 181.0, 30.0))],
                       ["frequencies", "peak_force:1"], band=(1000, 2000), band_step=10, unit_error=True, damping=0.02)
    assert s2.table.tolist() == table.tolist()
    # 1-D frequencies track the shapes, so every point is solved densely; without them the modes
    # come by rank-one updates, the same to rounding as dense solves
    assert s.modal_updates == 0
    fast = gearvib.sweep(gearvib.read_scene(str(N3)), {"mesh[3].position_angle": "0:180:30"}, ["peak_force:1"],
                         band=(1000, 2000), band_step=10, unit_error=True, damping=0.02)
    dense = gearvib.sweep(gearvib.read_scene(str(N3)), {"mesh[3].position_angle": "0:180:30"}, ["peak_force:1"],
                          band=(1000, 2000), band_step=10, unit_error=True, damping=0.02, dense_modes=True)
    assert (fast.modal_updates, dense.modal_updates) == (7, 0)
    assert np.allclose(fast.table, dense.table, rtol=1e-9, atol=0)


def test_an_exception_in_the_progress_callback_stops_the_sweep():
    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        gearvib.sweep(gearvib.read_scene(str(N3)), {"mesh[3].position_angle": "0:360:0.5"}, ["frequencies"], progress=stop)


HOSTILE = {
    "malformed": "[material\nyoungs_modulus = 1\n",
    "wrong_type": ("stiffness = 4.0e8", 'stiffness = "high"'),
    "nan": ("density = 7850.0", "density = nan"),
    "negative_size": ("face_width = 0.02", "face_width = -0.02"),
    "unknown_key": ("[damping]", "[damping]\nmodal_ratios = 0.02"),
    "duplicate_key": ("density = 7850.0", "density = 7850.0\ndensity = 7800.0"),
    "empty": "",
    "binary_junk": b"\x7fELF\x02\x01\x01\x00\x00\x00\x00",
    "deep_nesting": "a = " + "[" * 50000 + "]" * 50000,
    "many_meshes": None,  # built below
}


def hostile_text(name):
    base = N1.read_text()
    case = HOSTILE[name]
    if name == "many_meshes":
        return base + "[[mesh]]\n" * 20000
    if isinstance(case, tuple):
        assert case[0] in base
        return base.replace(case[0], case[1], 1)
    return case


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_scenes_raise_the_programs_message(name, run, tmp_path):
    path = tmp_path / (name + ".toml")
    text = hostile_text(name)
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    status, _, err = run("modes", path)
    assert status == 2
    line = err.strip()
    assert line.startswith("gearvib: error: ")
    with pytest.raises(gearvib.InputError) as e:
        gearvib.modes(gearvib.read_scene(str(path)))
    assert isinstance(e.value, ValueError)
    assert "gearvib: error: " + str(e.value) == line


def test_missing_file_and_directory(run, tmp_path):
    for path in (tmp_path / "nope.toml", tmp_path):
        status, _, err = run("modes", path)
        assert status == 2
        with pytest.raises(gearvib.InputError) as e:
            gearvib.read_scene(str(path))
        assert "gearvib: error: " + str(e.value) == err.strip()


def test_bad_keys_and_options_name_what_is_wrong():
    scene = gearvib.read_scene(str(N1))
    with pytest.raises(gearvib.InputError, match=r"mesh\[5\]"):
        scene.set("mesh[5].stiffness", 1e8)
    with pytest.raises(gearvib.InputError, match="no_such_key"):
        scene["no_such_key"] = 1.0
    bad = scene.copy()
    bad.set("mesh[1].stiffness", -1.0)  # checked when solved, with the file named
    with pytest.raises(gearvib.InputError, match=r"n1_spur_pair.toml: mesh\[1\]\.stiffness = -1"):
        gearvib.modes(bad)
    gearvib.modes(scene)  # the copy left the scene alone
    with pytest.raises(gearvib.InputError, match=r"modes = 0: must be >= 1"):
        gearvib.response(scene, modes=0, damping=0.02)
    with pytest.raises(gearvib.InputError, match=r"excite = 2"):
        gearvib.response(scene, excite=2, damping=0.02)
    with pytest.raises(gearvib.InputError, match=r"axis = 'sideways': must be one of mesh, excitation"):
        gearvib.response(scene, axis="sideways", damping=0.02)
    with pytest.raises(gearvib.InputError, match=r"to_hz = 10: must be above from_hz \(50 Hz\)"):
        gearvib.response(scene, from_hz=50, to_hz=10, damping=0.02)
    with pytest.raises(gearvib.InputError, match=r"damping"):
        gearvib.response(scene, damping=1.5)
    with pytest.raises(gearvib.InputError, match=r"shaft_model = 'wobbly'"):
        gearvib.modes(scene, shaft_model="wobbly")
    with pytest.raises(gearvib.InputError, match=r"sets\[mesh\[1\].stiffness\]"):
        gearvib.sweep(scene, {"mesh[1].stiffness": "1:0:x"}, ["frequencies"])
    with pytest.raises(gearvib.InputError):
        gearvib.sweep(scene, {"mesh[1].stiffness": "1e8:2e8:5e7"}, ["no_such_measure"])
    for sets in ("mesh[1].stiffness=1:2:1", [("mesh[1].stiffness",)], 5, [(1, "1:2:1")]):
        with pytest.raises(gearvib.InputError, match="sets: must be"):
            gearvib.sweep(scene, sets, ["frequencies"])
    with pytest.raises(TypeError):  # Python's own check of the call, before gearvib's
        gearvib.modes("scenes/n1_spur_pair.toml")


def test_the_response_errors_match_the_programs(run):
    status, _, err = run("response", N1, "--excite", 2, "--damping", 0.02)
    assert status == 2
    with pytest.raises(gearvib.InputError) as e:
        gearvib.response(gearvib.read_scene(str(N1)), excite=2, damping=0.02)
    # the same rule from the same check: the program names its flag, Python its keyword
    rule = "must be a mesh 1..1"
    assert err.strip() == "gearvib: error: --excite: 2: %s (%s)" % (rule, N1)
    assert str(e.value) == "%s: excite = 2: %s" % (N1, rule)


def test_importing_and_solving_the_lumped_model_never_loads_deal_ii():
    code = ("import gearvib; gearvib.modes(gearvib.read_scene('scenes/n1_spur_pair.toml'));"
            "maps = open('/proc/self/maps').read(); print('deal_II' in maps, 'gmsh' in maps)")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "False"]


def test_an_inaccurate_solve_warns_and_a_rigid_scene_is_still_answered():
    # a mesh 1e9 times stiffer than the bearings: the double solve stays accurate or says why
    scene = gearvib.read_scene(str(N1))
    scene.set("mesh[1].stiffness", 4e17)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = gearvib.modes(scene)
    assert m.status in ("success", "inaccurate")
    assert (m.status == "inaccurate") == any(issubclass(w.category, RuntimeWarning) for w in caught)


def test_a_misspelt_keyword_is_an_input_error_naming_the_nearest_one():
    scene = gearvib.read_scene(str(N1))
    with pytest.raises(gearvib.InputError, match=r"response\(\): unknown keyword 'to_hzz' \(did you mean 'to_hz'\?\)"):
        gearvib.response(scene, to_hzz=3000)
    with pytest.raises(gearvib.InputError, match=r"sweep\(\): unknown keyword 'bandstep' \(did you mean 'band_step'\?\)"):
        gearvib.sweep(scene, {"mesh[1].position_angle": "0:90:45"}, ["frequencies"], bandstep=3)
    with pytest.raises(gearvib.InputError, match=r"compare\(\): unknown keyword 'tolerence' \(did you mean 'tolerance'\?\)"):
        gearvib.compare(scene, tolerence=0.03)
    # the keywords that exist still reach the function
    assert gearvib.response(scene, to_hz=3000, damping=0.02).x_hz[-1] == 3000.0


def test_the_scene_template_is_a_scene_of_n_meshes_and_the_results_say_what_they_hold():
    for n in (1, 2, 3):
        text = gearvib.scene_template(meshes=n)
        m = gearvib.modes(gearvib.parse_scene(text, "template.toml"))
        assert len(m.frequencies_hz) == 12 * n + 2
        assert m.n_rigid == 5
    with pytest.raises(gearvib.InputError, match=r"meshes = 0: must lie in 1\.\.200"):
        gearvib.scene_template(meshes=0)
    scene = gearvib.read_scene(str(N1))
    m = gearvib.modes(scene)
    assert repr(m) == "<gearvib.Modes 14 modes (5 rigid), mode 6 at %.6g Hz to mode 14 at %.6g Hz, success>" % (
        m.frequencies_hz[5], m.frequencies_hz[13])
    r = gearvib.response(scene, from_hz=100, to_hz=4000, points=50, damping=0.02)
    assert repr(r).startswith("<gearvib.Response 50 points 100-4000 Hz (")
    s = gearvib.sweep(scene, {"mesh[1].pressure_angle": "15:25:5"}, ["frequencies"])
    assert repr(s).startswith("<gearvib.Sweep 3 points [mesh[1].pressure_angle, f1_hz, ")
    assert s.rigid_body_modes == 5
    for f in (gearvib.read_scene, gearvib.parse_scene, gearvib.scene_template, gearvib.modes, gearvib.response,
              gearvib.sweep, gearvib.fem, gearvib.compare, gearvib.update):
        assert f.__doc__ and len(f.__doc__) > 40, f


def test_a_pair_of_two_modules_warns_and_every_error_of_a_scene_is_raised_at_once():
    text = gearvib.scene_template(1).replace("pitch_radius = 0.0675", "pitch_radius = 0.0800")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gearvib.parse_scene(text, "two.toml")
    assert [str(w.message) for w in caught if issubclass(w.category, UserWarning)] and \
        "cannot mesh" in str(caught[0].message) and str(caught[0].message).startswith("two.toml:")
    with pytest.raises(gearvib.InputError) as e:
        gearvib.parse_scene('title = "x"\n', "bare.toml")
    assert str(e.value).count("\n") == 3 and "bare.toml: load: required key is missing" in str(e.value)


def test_an_interpreter_without_numpy_is_told_which_one_the_module_was_built_for():
    # numpy made unimportable: the compiled module's import fails, and the message names both interpreters
    code = "import sys; sys.modules['numpy'] = None; import gearvib"
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0
    assert "gearvib's compiled module does not load in " + sys.executable in r.stderr, r.stderr
    assert "It was built for " in r.stderr and "-DPython3_EXECUTABLE=" in r.stderr
