"""The repository itself: no large files outside the assets, no references a user cannot follow, a
README whose paths exist. The git-based checks skip outside a git checkout (e.g. an sdist)."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MAX_BYTES = 2 * 1024 * 1024  # tracked files larger than this belong in synloco/assets/ (the shipped weights)
ASSETS = "synloco/assets/"
TEXT_SUFFIXES = {".md", ".py", ".yaml", ".yml", ".toml", ".txt", ".cfg", ".ini"}
# References to a numbered development period or work item, or to documents outside the repository.
FORBIDDEN = [
    (re.compile(r"\bsessions?[ -]\d", re.I), "a numbered session"),
    (re.compile(r"\bstages? \d", re.I), "a numbered stage"),
    (re.compile(r"\b(issue|ticket|PR)s? ?#?\d", re.I), "an issue number"),
    (re.compile(r"(?<![\w&/#])#\d+\b"), "an issue number (#N)"),
    (re.compile(r"\bprevious default\b", re.I), "the previous default"),
    (re.compile(r"\bwork items?\b", re.I), "a work item"),
    (re.compile(r"\bSPEC\b|SPEC\.md|DESIGN\.md"), "SPEC.md / DESIGN.md (not in the repository)"),
]


def tracked_files() -> list[str]:
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=False)
    if out.returncode != 0:
        pytest.skip(f"git ls-files failed: {out.stderr.decode(errors='replace').strip()}")
    return [p for p in out.stdout.decode().split("\0") if p]


def test_no_large_file_is_tracked_outside_the_assets():
    """Checkpoints and run data are not committed: only the shipped policy, planner and the policy's
    training state in synloco/assets/ may be large."""
    large = [(p, (REPO / p).stat().st_size) for p in tracked_files()
             if not p.startswith(ASSETS) and (REPO / p).is_file() and (REPO / p).stat().st_size > MAX_BYTES]
    assert not large, f"tracked files over {MAX_BYTES / 2**20:g} MiB outside {ASSETS}: {large}"


def test_no_reference_to_development_periods_or_missing_documents():
    """README, results, code, configs and docstrings speak to users: none of the patterns in FORBIDDEN
    (numbered development periods, work items, references to documents users do not have;
    docs/paper_readings.md holds the paper's readings)."""
    this = Path(__file__).resolve().relative_to(REPO).as_posix()
    hits = []
    for path in tracked_files():
        if path == this or path == "CHANGELOG.md" or Path(path).suffix not in TEXT_SUFFIXES:
            continue
        if not (REPO / path).is_file():
            continue
        for n, line in enumerate((REPO / path).read_text(errors="replace").splitlines(), 1):
            hits += [f"{path}:{n}: {what}: {line.strip()[:120]}" for rx, what in FORBIDDEN if rx.search(line)]
    assert not hits, "\n".join(hits)


TOP_FOLDERS = ("synloco/", "conf/", "results/", "tests/", "benchmarks/", "docs/", "scripts/")


def readme_paths(text: str) -> set[str]:
    """Repository paths the README names, in backticks or as link / image targets: those under a
    top-level folder of the project, and top-level documents (``CHANGELOG.md``). Names of files
    inside run folders (``config.yaml``) and the folders commands create are not repository paths."""
    candidates = set(re.findall(r"`([^`\s]+)`", text)) | set(re.findall(r"\]\(([^)\s]+)\)", text))
    candidates |= set(re.findall(r"(?:^|[\s=`(])((?:%s)[\w./-]*)" % "|".join(TOP_FOLDERS), text, flags=re.M))
    paths = {c.rstrip(".,;:") for c in candidates}
    paths = {c for c in paths if re.fullmatch(r"[\w.-]+(/[\w.-]+)*/?", c)}
    return {c for c in paths if c.startswith(TOP_FOLDERS) or re.fullmatch(r"[A-Z_]+\.md", c)}


def test_every_path_the_readme_names_exists():
    text = (REPO / "README.md").read_text()
    paths = readme_paths(text)
    assert paths, "the README names no repository path"
    missing = sorted(p for p in paths if not (REPO / p).exists())
    assert not missing, f"README.md names paths that do not exist: {missing}"


def test_readme_opens_with_the_training_and_test_commands():
    blocks = re.findall(r"```(?:bash|sh)?\n(.*?)```", (REPO / "README.md").read_text(), flags=re.S)
    assert len(blocks) >= 2
    first_two = blocks[0] + blocks[1]
    assert "python -m synloco.train" in first_two and "pytest" in first_two
    assert "python -m synloco.train" in blocks[0] or "python -m synloco.train" in blocks[1]
