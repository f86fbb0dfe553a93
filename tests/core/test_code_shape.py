"""The pick loop reads like its docstring: every function of it is short."""

import ast
from pathlib import Path

PICK_LOOP = Path(__file__).resolve().parents[2] / "mvp_tasks" / "experiment" / "pick_loop.py"
MAX_LINES = 45


def test_every_pick_loop_function_is_at_most_45_lines():
    tree = ast.parse(PICK_LOOP.read_text())
    lengths = {node.name: node.end_lineno - node.lineno + 1 for node in ast.walk(tree)
               if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}
    assert {"reach", "choose", "execute", "run_attempt", "run_pile", "run_experiment"} <= set(lengths)
    assert {name: n for name, n in lengths.items() if n > MAX_LINES} == {}
