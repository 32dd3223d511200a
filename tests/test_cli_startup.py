"""``rigidring --help`` stays instant: building the whole command line loads neither NumPy nor
Numba (every subcommand imports its heavy modules inside its handler), and every package's
public names resolve."""

import subprocess
import sys

import pytest

CHECK = """
import sys
import rigidring.cli
rigidring.cli.build_parser()
heavy = sorted(m for m in ("numpy", "numba", "scipy", "mujoco", "control") if m in sys.modules)
print(",".join(heavy))
"""


def test_cli_parser_loads_no_heavy_module():
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""


@pytest.mark.parametrize("package", ["rigidring", "identify", "fe_backend", "fe_backend.soil"])
def test_lazy_public_names_resolve(package):
    import importlib

    mod = importlib.import_module(package)
    for name in mod.__all__:
        assert getattr(mod, name) is not None
    with pytest.raises(AttributeError, match="no attribute"):
        getattr(mod, "no_such_name")
