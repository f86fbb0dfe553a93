"""The command-line tools take Hydra's ``key=value`` overrides, as ``scripts/run.py`` does.

    python scripts/report.py source=multirun/2026-12-16/10-00-00 archive=true
    python scripts/stress.py piles=100 task.num_objects=10
    python scripts/report.py --help          # the tool's keys, with their defaults and meaning

Every CLI of the project speaks one grammar: ``scripts/run.py`` and ``scripts/train_ggcnn.py``
are ``@hydra.main`` apps (they need config groups, sweeps and launchers), and each tool composes
its own config, ``conf/tools/<tool>.yaml``, with the same overrides through Hydra's compose API:
lists are ``[a,b]``, an unknown key is refused, a key marked ``???`` must be given. A tool
writes no Hydra output folder and runs where it is started. A bad value (:class:`ToolError`,
naming the key, the value and what is allowed) prints ``error: ...`` and exits with 2.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from omegaconf import DictConfig

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


class ToolError(ValueError):
    """A tool's argument that cannot be used; the message names it, its value and what is allowed."""


def tool_config(name: str, overrides: Sequence[str] = ()) -> DictConfig:
    """``conf/tools/<name>.yaml`` with ``overrides`` (Hydra's override grammar)."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(f"tools/{name}", overrides=list(overrides))


def run_tool(name: str, doc: str, run: Callable[[DictConfig], int], argv: Sequence[str] | None = None) -> int:
    """Compose the tool's config from ``argv`` (default: the command line) and ``run`` it; its exit
    status. ``-h`` / ``--help`` prints ``doc`` and the tool's config file."""
    from hydra.errors import HydraException
    from omegaconf.errors import MissingMandatoryValue

    argv = sys.argv[1:] if argv is None else list(argv)
    if any(a in ("-h", "--help") for a in argv):
        print(doc.strip() + "\n\nKeys (conf/tools/" + name + ".yaml; override with key=value):\n")
        print((CONF_DIR / "tools" / f"{name}.yaml").read_text())
        return 0
    flags = [a for a in argv if a.startswith("-")]
    try:
        if flags:
            raise ToolError(f"{flags[0]!r}: the tools take key=value overrides, not flags "
                            f"(see python scripts/{name}.py --help)")
        return int(run(tool_config(name, argv)) or 0)
    except MissingMandatoryValue as exc:
        message = f"{exc.full_key} is required: give {exc.full_key}=..."
    except HydraException as exc:
        message = str(exc).splitlines()[0]
        if message.startswith("Could not override"):  # Hydra's hint would add the key, unused
            keys = ", ".join(k for k in tool_config(name) if k != "hydra")
            message = f"{message[len('Could not override '):].rstrip('.')} is not a key of {name} (its keys: {keys})"
    except ValueError as exc:  # ToolError, and the plugins' and validation's named checks
        message = str(exc)
    print(f"error: {message}", file=sys.stderr)
    return 2
