"""The Python module's FE model and compare against the gearvib program: the same JSON, the
same errors, progress through a callback, and the GIL released while the FE model runs."""
import json
import threading
import time

import pytest

import gearvib
from conftest import ROOT

pytestmark = pytest.mark.skipif(not gearvib.has_fem(), reason="gearvib was built without its FE model")

N1 = ROOT / "scenes" / "n1_spur_pair.toml"

# What differs between two runs of the same computation: wall times and memory.
VOLATILE = {"seconds", "peak_rss_mb", "wall_seconds", "peak_rss_mb_per_rank"}


def without_volatile(value):
    if isinstance(value, dict):
        return {k: without_volatile(v) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [without_volatile(v) for v in value]
    return value


def test_fem_equals_the_programs_json(run, tmp_path):
    out = tmp_path / "fem.json"
    status, _, err = run("fem", N1, "--order", 1, "--json", out, "-q")
    assert status == 0, err
    cli = json.loads(out.read_text())
    lines = []
    f = gearvib.fem(gearvib.read_scene(str(N1)), order=1, progress=lines.append)
    assert without_volatile(f.data) == without_volatile(cli)
    assert f.frequencies_hz.tolist() == cli["frequencies_hz"]
    assert f.fitted_shapes.T.tolist() == cli["fitted_shapes"]
    assert any(line.startswith("mesh: ") for line in lines), lines
    vtu = tmp_path / "modes.vtu"
    f.write_vtu(vtu)
    assert vtu.read_text().startswith("<?xml")


def test_fem_with_slepc_equals_the_programs_json(run, tmp_path):
    # SLEPc starts PETSc and MPI inside the interpreter on first use; the same modes as the program
    out = tmp_path / "fem.json"
    status, _, err = run("fem", N1, "--order", 1, "--eigensolver", "slepc", "--json", out, "-q")
    assert status == 0, err
    cli = json.loads(out.read_text())
    assert "SLEPc" in cli["solver"]
    f = gearvib.fem(gearvib.read_scene(str(N1)), order=1, eigensolver="slepc")
    assert without_volatile(f.data) == without_volatile(cli)


def compare_both(run, tmp_path, scene, *args, **keywords):
    out = tmp_path / "correlation.json"
    status, _, err = run("compare", scene, "--json", out, "-q", *args)
    assert status in (0, 1), err
    cli = json.loads(out.read_text())
    c = gearvib.compare(gearvib.read_scene(str(scene)), **keywords)
    return status, cli, c


def test_compare_equals_the_programs_json_and_verdict(run, tmp_path):
    status, cli, c = compare_both(run, tmp_path, N1)
    assert without_volatile(c.data) == without_volatile(cli)
    assert c.passed == (status == 0) == cli["pass"]
    assert c.verdict == "PASS"
    assert c.summary == cli["summary"]
    # what the compare issues added is there: assumptions, stiffness ratios, the calibrated model
    assert c.assumptions and c.stiffness and "pairs" in c.calibrated
    p = c.pair(c.pairs[0]["lumped_mode"])
    assert abs(p["delta"]) < 0.03 and p["pass"]
    c.write_report(tmp_path / "report")
    assert (tmp_path / "report" / "report.html").exists()


@pytest.mark.heavy
@pytest.mark.parametrize("name", ["n2_dual_mesh", "n3_trihelical", "n3_mixed_shafts"])
def test_compare_equals_the_program_on_the_larger_examples(name, run, tmp_path):
    status, cli, c = compare_both(run, tmp_path, ROOT / "scenes" / (name + ".toml"))
    assert without_volatile(c.data) == without_volatile(cli)
    assert c.passed == (status == 0)


def test_the_fe_run_releases_the_gil():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    counter = threading.Thread(target=count)
    counter.start()
    t0 = time.monotonic()
    try:
        gearvib.fem(gearvib.read_scene(str(N1)), order=1)
    finally:
        t1 = time.monotonic()
        done.set()
        counter.join()
    during = [t for t in ticks if t0 < t < t1]
    # the counter kept running through the solve (with the GIL held it would not tick at all);
    # a tenth of its free pace leaves room for a loaded machine
    assert len(during) > max(5, 0.1 * (t1 - t0) / 0.01), (len(during), t1 - t0)


def test_an_exception_in_progress_stops_the_fe_run():
    class Stop(Exception):
        pass

    def stop(line):
        if line.startswith("mesh: "):
            raise Stop(line)

    with pytest.raises(Stop):
        gearvib.fem(gearvib.read_scene(str(N1)), order=1, progress=stop)
    # the module is still usable afterwards
    assert gearvib.fem(gearvib.read_scene(str(N1)), order=1).status == "success"


def test_fe_errors_are_the_programs(run, tmp_path):
    missing = tmp_path / "missing.msh"
    status, _, err = run("fem", N1, "--mesh", missing, "-q")
    assert status == 2
    with pytest.raises(gearvib.InputError) as e:
        gearvib.fem(gearvib.read_scene(str(N1)), mesh=missing)
    assert "gearvib: error: " + str(e.value) == err.strip()
    scene = gearvib.read_scene(str(N1))
    for keywords, pattern in [({"order": 3}, "order = 3: must be 1 or 2"),
                              ({"geometry": "wavy"}, "geometry = 'wavy': must be one of curved, straight"),
                              ({"coupling": "glue"}, "coupling = 'glue'"),
                              ({"element_size": -1.0}, "element_size = -1: must be > 0 m"),
                              ({"corner_refinement": 1.5}, r"corner_refinement = 1.5: must lie in \(0, 1\]"),
                              ({"corner_refinement": 0.0}, r"corner_refinement = 0: must lie in \(0, 1\]"),
                              ({"shift": 5.0}, "shift = 5: must be < 0"),
                              ({"eigensolver": "qr"}, "eigensolver = 'qr'")]:
        with pytest.raises(gearvib.InputError, match=pattern):
            gearvib.fem(scene, **keywords)
    with pytest.raises(gearvib.InputError, match="mac_floor = 2"):
        gearvib.compare(scene, mac_floor=2.0)
    with pytest.raises(gearvib.InputError, match=r"band = \(0, -5\): need 0 <= FROM < TO \(Hz\)"):
        gearvib.compare(scene, band=-5.0)
    # a range, as the program's --band FROM:TO
    with pytest.raises(gearvib.InputError, match=r"band = \(3000, 1000\): need 0 <= FROM < TO \(Hz\)"):
        gearvib.compare(scene, band=(3000, 1000))
    with pytest.raises(gearvib.InputError, match=r"band: expected TO or \(FROM, TO\) in Hz"):
        gearvib.update(scene, band=(1, 2, 3))
    # the tolerance is a fraction, by the same rule as the program's --tolerance
    with pytest.raises(gearvib.InputError, match=r"tolerance = 3: must lie in \(0, 1\): a fraction of f_FE"):
        gearvib.compare(scene, tolerance=3)
    # a mesh file that is not one: the reader's message, with the file named
    junk = tmp_path / "junk.msh"
    junk.write_text("$MeshFormat\n9.9 0 8\n$EndMeshFormat\n")
    status, _, err = run("fem", N1, "--mesh", junk, "-q")
    with pytest.raises(gearvib.InputError) as e:
        gearvib.fem(scene, mesh=junk)
    assert status == 2 and "gearvib: error: " + str(e.value) == err.strip()


SOFT_GEAR = ROOT / "examples" / "attribution" / "soft_gear_pair.toml"


def test_update_equals_the_program_and_its_scene_reads_back(run, tmp_path):
    status, out, err = run("update", SOFT_GEAR, "--out", tmp_path / "cli")  # not -q: its verdict line is checked below
    cli = json.loads((tmp_path / "cli" / "update.json").read_text())
    u = gearvib.update(gearvib.read_scene(str(SOFT_GEAR)))
    volatile = VOLATILE | {"fe_seconds", "fit_seconds", "verdict_seconds", "fraction_of_fe", "updated_scene"}
    strip = lambda v: {k: strip(x) for k, x in v.items() if k not in volatile} if isinstance(v, dict) else (
        [strip(x) for x in v] if isinstance(v, list) else v)
    assert strip(u.data) == strip(cli)
    assert u.passed == (status == 0) == cli["pass_after"]
    assert cli["verdict"]["after"]["passed"] >= cli["verdict"]["before"]["passed"] + 4
    assert u.parameter("mesh[1].gear.bearing.tilt[1]")["ratio"] < 0.2
    path = u.write(tmp_path / "py")
    scene = gearvib.read_scene(path)
    assert scene is not None
    for name in ["updated.toml", "update.json", "update.md", "update.html", "parameters.svg", "delta_f.svg"]:
        assert (tmp_path / "py" / name).exists(), name
    # the program's verdict line names the updated scene
    assert out.strip().endswith("(" + str(tmp_path / "cli" / "updated.toml") + ")")
    # from compare's JSON: the same fit, without the FE solve
    run("compare", SOFT_GEAR, "--json", tmp_path / "c.json", "-q")
    reused = gearvib.update(gearvib.read_scene(str(SOFT_GEAR)), from_json=tmp_path / "c.json")
    assert [p["factor"] for p in reused.parameters] == [p["factor"] for p in u.parameters]
    status, _, _ = run("update", SOFT_GEAR, "--out", tmp_path / "from", "--from", tmp_path / "c.json", "-q")
    assert json.loads((tmp_path / "from" / "update.json").read_text())["parameters"] == cli["parameters"]


def test_update_errors_are_the_programs(run, tmp_path):
    status, _, err = run("update", SOFT_GEAR, "--out", tmp_path / "o", "--parameters", "mesh[1].gear.bearing.tlt[1]")
    assert status == 2
    assert "did you mean 'mesh[1].gear.bearing.tilt[1]'" in err
    assert not (tmp_path / "o" / "updated.toml").exists()
    with pytest.raises(gearvib.InputError, match=r"did you mean 'mesh\[1\].gear.bearing.tilt\[1\]'"):
        gearvib.update(gearvib.read_scene(str(SOFT_GEAR)), parameters=["mesh[1].gear.bearing.tlt[1]"])
    with pytest.raises(gearvib.InputError, match="regularisation = -1"):
        gearvib.update(gearvib.read_scene(str(SOFT_GEAR)), regularisation=-1.0)
    status, _, err = run("update", SOFT_GEAR, "--out", tmp_path / "o", "--weight", "3:2")
    assert status == 2 and "--weight: 3:2: must be MODE=W" in err
