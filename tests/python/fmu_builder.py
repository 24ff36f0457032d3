"""Test FMUs built from the sources in tests/fmus with the system C compiler, the plants' FMI 2.0
wrapper (plants/common) and fmpy's FMI headers: hermetic (nothing fetched), as a user's tool
would export them. The C++ tests get the same FMUs from CMake (plants/CMakeLists.txt)."""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def build_fmu(name: str, folder: Path) -> Path:
    """``folder/NAME.fmu`` from tests/fmus/NAME (model.c, modelDescription.xml)."""
    import fmpy

    source = ROOT / "tests" / "fmus" / name
    headers = Path(fmpy.__file__).resolve().parent / "c-code"
    compiler = shutil.which(os.environ.get("CC", "") or "cc") or shutil.which("gcc")
    assert compiler, "no C compiler"
    bits = "64" if platform.architecture()[0] == "64bit" else "32"
    binary = folder / f"{name}_stage" / "binaries" / f"linux{bits}" / f"{name}.so"
    binary.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden",
                    f"-I{ROOT / 'plants' / 'common'}", f"-I{ROOT / 'plants' / 'dc_motor_pendulum'}", f"-I{headers}",
                    str(ROOT / "plants" / "common" / "fmi2_cosim.c"), str(source / "model.c"),
                    "-o", str(binary), "-lm"], check=True, capture_output=True, text=True)
    fmu = folder / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.write(source / "modelDescription.xml", "modelDescription.xml")
        archive.write(binary, f"binaries/linux{bits}/{name}.so")
    return fmu
