"""The aircraft files on disk are exactly what the generator writes (one source for every number)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_aircraft_xml_is_up_to_date_with_generator():
    spec = importlib.util.spec_from_file_location("make_fw", ROOT / "data/aero/make_flying_wing.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    for path, text in gen.files().items():
        assert path.read_text() == text, f"{path} is stale: run python data/aero/make_flying_wing.py"


def test_the_regenerate_command_is_one_a_user_can_run():
    """The aircraft's README and the generator's docstring said to run
    /work/venv/bin/python, an interpreter of the machine they were written on."""
    for path in (ROOT / "aircraft/flying_wing/README.md", ROOT / "data/aero/make_flying_wing.py"):
        text = path.read_text()
        assert "python data/aero/make_flying_wing.py" in text and "/work/" not in text, path
