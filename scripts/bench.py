"""Speed figures of mvp_tasks: medians of several runs, printed (``json=true``: one JSON object).

    python scripts/bench.py                        # every part
    python scripts/bench.py parts=[planning,arm]   # some parts
    python scripts/bench.py json=true              # machine-readable

Each part is a module ``scripts/benchmarks/<part>.py`` with ``run(repeats) -> dict``
mapping a figure's name to its value (seconds unless the name says otherwise).
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

from mvp_tasks.cli import ToolError, run_tool

PARTS = ("world", "arm", "perception", "planning", "pick")


def bench(cfg) -> int:
    parts = list(cfg.parts) or list(PARTS)
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise ToolError(f"parts={parts}: unknown part(s) {unknown}; choose from {list(PARTS)}")
    if isinstance(cfg.repeats, bool) or not isinstance(cfg.repeats, int) or cfg.repeats < 1:
        raise ToolError(f"repeats must be an integer >= 1, got {cfg.repeats!r}")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    figures: dict[str, dict] = {}
    for part in parts:
        module = importlib.import_module(f"benchmarks.{part}")
        figures[part] = module.run(cfg.repeats)
        if not cfg.json:
            print(f"[{part}]")
            for name, value in figures[part].items():
                print(f"  {name:<48} {value:.4g}" if isinstance(value, float) else f"  {name:<48} {value}")
    if cfg.json:
        print(json.dumps(figures, indent=2))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_tool("bench", __doc__, bench, argv)


if __name__ == "__main__":
    raise SystemExit(main())
