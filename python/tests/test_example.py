"""examples/python_main_job.py runs end to end (with fewer samples) and writes every file
of the main job."""
import os
import subprocess
import sys

from conftest import ROOT


def test_main_job(tmp):
    env = dict(os.environ)
    subprocess.run([sys.executable, str(ROOT / "examples" / "python_main_job.py"), "--out",
                    str(tmp), "--samples", "60"], check=True, env=env, capture_output=True)
    name = "demosthenes_photoscan_lowres"
    for suffix in ("_distance.ply", "_distance.tsv", "_filled.ply", "_filled.png", ".form",
                   "_field.ply", "_field.png"):
        assert (tmp / f"{name}{suffix}").stat().st_size > 0, suffix
    rows = (tmp / f"{name}_distance.tsv").read_text().splitlines()
    assert rows[0] == "vertex\tdistance\tedges\trim_edges" and len(rows) == 8395
    print(f"main job wrote {len(list(tmp.iterdir()))} files")
