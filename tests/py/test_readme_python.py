"""The README's "From Python" examples run as written, each in a fresh interpreter (so its
imports are enough on their own)."""
import re
import subprocess
import sys

import pytest

from conftest import ROOT


def _examples():
    text = (ROOT / "README.md").read_text()
    m = re.search(r"^## From Python\n(.*?)^## ", text, re.S | re.M)
    assert m, "README.md has no 'From Python' section"
    return re.findall(r"^```python\n(.*?)^```", m.group(1), re.S | re.M)


def test_the_section_has_its_examples():
    blocks = _examples()
    assert len(blocks) == 4
    joined = "\n".join(blocks)
    for needle in ("gymnasium.make(", "ParallelEnv", "make_vec(", "decrl.learn(", "decrl.train(",
                   "logs.frame("):
        assert needle in joined


@pytest.mark.parametrize("index", range(4))
def test_example_runs(index):
    code = _examples()[index]
    r = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True,
                       text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0, r.stderr
