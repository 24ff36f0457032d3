"""Test FMUs built from the sources in tests/fmus with the system C compiler, one of the plants' FMI
wrappers (plants/common: fmi2_cosim.c, fmi2_me.c or fmi3_cosim.c) and fmpy's FMI headers: hermetic (nothing fetched), as a user's tool
would export them. The C++ tests get the same FMUs from CMake (plants/CMakeLists.txt)."""

from __future__ import annotations

import atexit
import itertools
import os
import platform
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from typing import Dict, Sequence, Tuple

ROOT = Path(__file__).resolve().parents[2]


#: The wrappers in plants/common: the FMI 2.0 ones by the interface they implement, and FMI 3.0
#: co-simulation; "none" for an FMU whose sources implement the FMI functions themselves.
WRAPPERS = {"cs": "fmi2_cosim.c", "me": "fmi2_me.c", "fmi3": "fmi3_cosim.c", "none": None}


#: The FMUs built in this test session, by their arguments: a second request copies the first one's
#: file (the sources do not change during a session; several modules build the same FMU, and a
#: compile costs about a second in CI). The cache keeps its own copy, in a folder no test is handed,
#: so that a test that rewrites or truncates the FMU it was given cannot change what the next gets.
_BUILT: Dict[Tuple[str, str, Tuple[str, ...], str], Path] = {}
_CACHE = Path(tempfile.mkdtemp(prefix="lspi-test-fmus-"))
_SERIAL = itertools.count()
atexit.register(shutil.rmtree, _CACHE, True)


def build_fmu(name: str, folder: Path, wrapper: str = "cs", *,
              extra_flags: Sequence[str] = (), model_description: Path | None = None) -> Path:
    """``folder/NAME.fmu`` from tests/fmus/NAME (model.c, modelDescription.xml).

    Parameters
    ----------
    name : str
        The folder in tests/fmus.
    folder : Path
        Where the FMU (and its staging folder) is written.
    wrapper : {"cs", "me", "fmi3"}
        Link the FMI 2.0 co-simulation wrapper (fmi2_cosim.c), the FMI 2.0 Model Exchange one
        (fmi2_me.c), both in binaries/linux64, or the FMI 3.0 co-simulation one (fmi3_cosim.c,
        binaries/x86_64-linux); it must match the interface and fmiVersion that the model
        description declares. With "none", every ``*.c`` file of the folder is compiled and no
        wrapper (an FMU that implements the FMI 2.0 functions itself, such as tests/fmus/faulty).
    extra_flags : sequence of str
        More compiler flags (e.g. ``-Wall -Wextra -Werror``).
    model_description : Path, optional
        Package this modelDescription.xml instead of the folder's (e.g. one that declares another
        capability for the same binary).
    """
    import fmpy

    if wrapper not in WRAPPERS:
        raise ValueError(f"wrapper: expected one of {sorted(WRAPPERS)}, got {wrapper!r}")
    # (the model description by its content: a test may write another one at the same path)
    key = (name, wrapper, tuple(extra_flags), model_description.read_text(encoding="utf-8") if model_description else "")
    fmu = folder / f"{name}.fmu"
    built = _BUILT.get(key)
    if built is not None and built.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, fmu)
        return fmu
    source = ROOT / "tests" / "fmus" / name
    headers = Path(fmpy.__file__).resolve().parent / "c-code"
    compiler = shutil.which(os.environ.get("CC", "") or "cc") or shutil.which("gcc")
    assert compiler, "no C compiler"
    bits = "64" if platform.architecture()[0] == "64bit" else "32"
    platform_dir = fmpy.platform_tuple if wrapper == "fmi3" else f"linux{bits}"
    binary = folder / f"{name}_stage" / "binaries" / platform_dir / f"{name}.so"
    binary.parent.mkdir(parents=True, exist_ok=True)
    wrapper_file = WRAPPERS[wrapper]
    sources = ([str(ROOT / "plants" / "common" / wrapper_file), str(source / "model.c")]
               if wrapper_file is not None else [str(p) for p in sorted(source.glob("*.c"))])
    subprocess.run([compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", *extra_flags,
                    f"-I{ROOT / 'plants' / 'common'}", f"-I{ROOT / 'plants' / 'dc_motor_pendulum'}",
                    f"-I{ROOT / 'plants' / 'car_on_hill'}", f"-I{ROOT / 'plants' / 'two_link_arm'}", f"-I{headers}",
                    *sources,
                    "-o", str(binary), "-lm"], check=True, capture_output=True, text=True)
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.write(model_description or source / "modelDescription.xml", "modelDescription.xml")
        archive.write(binary, f"binaries/{platform_dir}/{name}.so")
    kept = _CACHE / f"{next(_SERIAL)}-{name}.fmu"  # a name of its own, whatever was built before
    shutil.copyfile(fmu, kept)
    _BUILT[key] = kept
    return fmu
