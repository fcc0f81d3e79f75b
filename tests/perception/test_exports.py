"""The package exports what it documents, sorted."""

from __future__ import annotations

from isana import perception


def test_all_is_sorted_and_every_name_exists() -> None:
    assert list(perception.__all__) == sorted(perception.__all__)
    for name in perception.__all__:
        assert hasattr(perception, name), name


def test_the_engine_package_imports_no_io_or_terminal_code() -> None:
    import subprocess
    import sys

    code = ("import sys, isana.perception, isana.perception.synthetic, isana.perception.render, "
            "isana.perception.reference, isana.perception.evaluation; "
            "bad = [m for m in sys.modules if m.startswith(('isana.io', 'isana.hmi', 'textual'))]; "
            "print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
