"""The README's Python examples run as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_python_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for code in blocks:  # later blocks may use what earlier ones defined, as a reader would
        exec(compile(code, str(README), "exec"), namespace)
    assert namespace["plan"].status == "optimal"
    assert namespace["com"][0, 0] > 3.0  # the loop walked forward
