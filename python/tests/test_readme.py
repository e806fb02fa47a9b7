"""The README's Python example runs as written, on a shorter run: its one block of Python is taken
from README.md, with time.duration 300 made 60 (u_* = 7 sets transport going from the bed at rest within ~20) and the folder put in a temporary one."""
import os
import re

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_the_readme_python_example_runs(tmp_path, monkeypatch):
    with open(os.path.join(REPO, "README.md")) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    example = [b for b in blocks if "import ripples" in b]
    assert len(example) == 1, "README.md should hold one Python example that imports ripples"
    code = example[0]
    assert '"time.duration": 300' in code and '"out7"' in code
    code = code.replace('"time.duration": 300', '"time.duration": 60').replace('progress="bar"', "progress=False")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert len(namespace["t"]) == len(namespace["q"]) > 100  # the time series, read back
    assert namespace["q"][len(namespace["q"]) // 2:].mean() > 0.3  # in transport (q_s ~ 2 at u_* = 7)
    for name in ("fig_s3a_profiles.png", "fig_s4_hop_lengths.png", "fig_s5a_flux_share.png"):
        assert (tmp_path / "out7" / "figures" / name).stat().st_size > 10_000, name
