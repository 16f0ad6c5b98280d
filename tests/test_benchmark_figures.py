"""Benchmark figures live in one place, ``bench/RESULTS.md`` (issue 21).

Speed figures copied into docstrings, comments and manual pages go stale the day the code or the
machine changes (``kinematics/fk.py`` carried a 40-line benchmark diary; a manual page said the
half-angle ``tan`` was 3x ``sin`` + ``cos``, measured 1.44x). This test finds timing figures in the
packages, the manual and the README: a speed ratio ("4x slower", "1.2x real time"), a time per
unit ("5.4 ms/frame", "0.8 ms per QP"), two timings set against each other ("320 against 72 µs"),
a CPU / wall time, a percentage faster or slower. Goals ("the goal of 1 ms/frame") and the
retime operator's factor are not figures.
"""

import functools
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("kinematics", "figures", "face", "dynamics", "kinetoscope")

_NUM = r"\d+(?:\.\d+)?(?:-\d+(?:\.\d+)?)?"
FIGURE = re.compile(rf"""(
    \b{_NUM}\s?x\s(?:faster|slower|more|less|serial|MuJoCo|mink|scipy|numpy|ikpy|pinocchio|this\ engine)
  | \b{_NUM}\s?(?:x|times)\s(?:real\ time|faster|slower)
  | \b{_NUM}\s?(?:ms|µs|us)\s?(?:/|\ per\ )(?:frame|pose|call|QP|step|target|slerp|iteration)
  | \b{_NUM}\s?(?:ms|µs)\s(?:against|vs\.?|instead\ of)\s\d
  | \b{_NUM}\s(?:against|vs\.?)\s{_NUM}\s?(?:ms|µs)
  | \b{_NUM}\s?(?:ms|µs|s)\sof\s(?:CPU|wall)
  | \b{_NUM}\s?(?:ms|µs)\sfor\sours
  | \b{_NUM}%\s(?:faster|slower)
)""", re.VERBOSE)
#: a line that states a goal or the retime operator's speed factor quotes no measurement
NOT_A_FIGURE = re.compile(r"\bgoals?\b|retime", re.IGNORECASE)

#: Figures in files this work item could not edit (other helpers own them this session); they
#: are to move to bench/RESULTS.md. Nothing may be added here.
KNOWN = {
    ("kinematics/ik/analytic.py", "4x slower"),
    ("kinematics/ik/analytic.py", "320 against 72 µs"),
    ("kinematics/ik/single.py", "0.9 against 1.4 µs"),
}


def _files():
    for pkg in PACKAGES:
        yield from sorted((ROOT / pkg).rglob("*.py"))
    yield from sorted((ROOT / "docs").rglob("*.md"))
    yield ROOT / "README.md"


@functools.cache
def _figures() -> tuple:
    return tuple(_scan())


def _scan():
    for path in _files():
        rel = path.relative_to(ROOT).as_posix()
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        # matched over line breaks (prose wraps), reported at the line where the figure starts
        for m in FIGURE.finditer(re.sub(r"\s", " ", text)):
            n, end = text.count("\n", 0, m.start()), text.count("\n", 0, m.end())
            line = " ".join(lines[n:end + 1])
            if not NOT_A_FIGURE.search(line):
                yield rel, n + 1, re.sub(r"\s+", " ", m.group(0)), line.strip()


def test_the_pattern_finds_the_figures_it_is_for():
    for text in ("the kernel is 1.9x this engine", "about 3x faster than calling both",
                 "LBS 5.39 ms/frame wall", "about 0.66 ms per frame", "320 against 72 µs",
                 "about 3.1 ms of CPU", "first measured 12% slower", "1.13-1.29x real time",
                 "0.15 ms instead of 0.5 ms", "175 ms for ours vs 1584 ms"):
        assert FIGURE.search(text), text
    for text in ("a 2 ms timestep", "runs under 50 ms dropped", "frames per second",
                 "4x4 transforms", "(3, F) column pair", "24 keys/s"):
        assert not FIGURE.search(text), text


def test_benchmark_figures_only_in_bench_results():
    found = [(rel, n, fig, line) for rel, n, fig, line in _figures() if (rel, fig) not in KNOWN]
    assert not found, "benchmark figures outside bench/RESULTS.md (move them there, point to it):\n" + "\n".join(
        f"{rel}:{n}: {fig!r} in {line[:90]!r}" for rel, n, fig, line in found)


def test_known_exceptions_are_still_there():
    """An exception that is gone is removed from KNOWN, so the list only shrinks."""
    seen = {(rel, fig) for rel, _n, fig, _line in _figures()}
    assert KNOWN <= seen, sorted(KNOWN - seen)
