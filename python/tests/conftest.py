import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def ftnav_bin():
    """The ftnav command-line binary: $FTNAV_BIN, else the workspace's target folder."""
    given = os.environ.get("FTNAV_BIN")
    if given:
        return given
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "ftnav"
        if p.is_file():
            return str(p)
    found = shutil.which("ftnav")
    if found:
        return found
    pytest.skip("no ftnav binary: build it with `cargo build -p ftnav-cli` or set FTNAV_BIN")


def ray_runtime_env(folder):
    """A Ray runtime env whose workers start in `folder` (an empty folder), so that they
    import the installed ftnav, not the source folder python/ftnav/ (which has no compiled
    module) when the tests run from python/."""
    folder = Path(folder) / "ray-working-dir"
    folder.mkdir(exist_ok=True)
    return {"working_dir": str(folder)}
