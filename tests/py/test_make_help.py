"""`make help` lists every target of the Makefile and mk/*.mk, one line each."""
import re
import subprocess

from conftest import ROOT


def phony_targets():
    """Every target named in a .PHONY line (continuations included) of Makefile and mk/*.mk."""
    out = []
    for f in [ROOT / "Makefile", *sorted((ROOT / "mk").glob("*.mk"))]:
        text = f.read_text().replace("\\\n", " ")
        for m in re.finditer(r"^\.PHONY:(.*)$", text, re.M):
            out += m.group(1).split()
    return out


def test_make_help_lists_every_target():
    r = subprocess.run(["make", "--no-print-directory", "-s", "help"], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    listed = {}
    for line in r.stdout.splitlines()[1:]:
        m = re.match(r"  make (\S+) +(\S.*)$", line)
        assert m, f"not a 'make TARGET  text' line: {line!r}"
        assert m.group(1) not in listed, f"{m.group(1)} listed twice"
        listed[m.group(1)] = m.group(2)
    targets = phony_targets()
    assert len(targets) > 20
    missing = [t for t in targets if t not in listed]
    assert not missing, f"make help does not list {missing}"
    unknown = [t for t in listed if t not in targets]
    assert not unknown, f"make help lists {unknown}, which are not .PHONY targets"
