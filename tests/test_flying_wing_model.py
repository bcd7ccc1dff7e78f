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
