"""README.md's five-line Python example, extracted from the README and run as written (in a
folder holding the example/images/ that `longstream example` makes, as the README's
quick start does)."""
import os
import re
import subprocess
import sys

from conftest import run_cli


def readme_python_block(source_dir):
    text = (source_dir / "README.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```$", text, flags=re.S | re.M)
    assert len(blocks) == 1, f"README.md has {len(blocks)} python blocks, expected the one example"
    return blocks[0]


def test_readme_example_runs_as_written(cli, source_dir, tmp_path):
    code = readme_python_block(source_dir)
    assert len(code.strip().splitlines()) == 5, code
    run_cli(cli, "example", "--output", tmp_path / "example" / "images", "--frames", 2)
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert "[vulkan validation]" not in r.stderr, r.stderr
    lines = r.stdout.splitlines()
    assert [line.split()[0] for line in lines] == ["0", "1"], r.stdout
    # Each line: the frame index and the camera position, three finite numbers.
    for line in lines:
        numbers = line.split(maxsplit=1)[1].strip("[]").split()
        assert len(numbers) == 3 and all(abs(float(n)) < 1e6 for n in numbers), line
