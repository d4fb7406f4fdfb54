"""Coverage-guided fuzzing of every reader of user files (atheris, libFuzzer).

    python -m pip install ".[fuzz]"
    python fuzz/fuzz_readers.py device -runs=1000000      # one reader
    python fuzz/fuzz_readers.py all -runs=1000000         # each reader in turn

Readers: ``device``, ``machine``, ``vehicle`` (TOML), ``record``,
``measurement`` (CSV) and ``value`` (a unit string). Each input is decoded
as UTF-8 (bytes that are not go through the file reader, which must refuse
them) and given to the reader. The only acceptable failure is
:class:`emdamper.InputError`, with a one-line message; anything else (a
traceback, a hang, a crash) is a finding, which libFuzzer saves as
``crash-*`` and this script stops on. The seed corpus is written from
emdamper's own writers, so every run starts from valid files of each kind.
Extra libFuzzer options (``-max_total_time=600``, ``-jobs=2``) pass through.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import atheris

with atheris.instrument_imports():
    import emdamper.io.devices
    import emdamper.io.files
    import emdamper.io.machines
    import emdamper.io.measurements
    import emdamper.io.records
    import emdamper.io.units
    import emdamper.io.vehicles
    from emdamper.errors import InputError


def _text(data: bytes) -> str | None:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def _through_a_file(data: bytes, kind: str) -> None:
    # Bytes that are not UTF-8 must be refused by the one file reader.
    with tempfile.NamedTemporaryFile(suffix=".txt", delete=False) as handle:
        handle.write(data)
    try:
        emdamper.io.files.read_text(handle.name, kind)
    finally:
        os.unlink(handle.name)


READERS: dict[str, Callable[[str], object]] = {
    "device": lambda text: emdamper.io.devices.device_from_toml(text, "fuzz", "fuzz.toml"),
    "machine": lambda text: emdamper.io.machines.machine_from_toml(text, "fuzz.toml"),
    "vehicle": lambda text: emdamper.io.vehicles.vehicle_from_toml(text, "fuzz", "fuzz.toml"),
    "record": lambda text: emdamper.io.records.record_from_csv(text, "fuzz.csv"),
    "measurement": lambda text: emdamper.io.measurements.frequency_data_from_csv(
        text, "H_v", source="fuzz.csv"
    ),
    "value": lambda text: emdamper.io.units.to_si(
        "k_m", text, emdamper.io.units.Unit("N/m", "N/m")
    ),
}


def _seeds() -> dict[str, list[str]]:
    """Valid inputs of each kind, from emdamper's own writers."""
    import numpy as np

    from emdamper import EHA, ROT, Device, RotaryDesign
    from emdamper.identification.synthesis import synthesize_frequency
    from emdamper.io import device_to_toml
    from emdamper.io.measurements import frequency_data_to_csv
    from emdamper.io.records import record_to_csv
    from emdamper.simulation import sine

    rotary = Device.from_rotary(
        "R",
        RotaryDesign(
            J_out=2e-3, Gamma_out=1e-3, tau=0.01, c_1=1e4, c_m=50.0, k_m=2e5, m_linear=0.5
        ),
    )
    machine = (
        '[machine]\nk_t = 0.5\nk_e = 0.5\nR = "0.2 ohm"\nL = "0.5 mH"\n'
        'tau_m = "8.3 mm/rad"\ncurrent_limit = "40 A"\n'
    )
    quarter = 'm_s = "300 kg"\nm_u = 40.0\nk_s = "16 kN/m"\nk_t = 1.9e5\nc_s = 300.0\n'
    half = (
        "m_s = 600.0\nI_y = 900.0\na = 1.2\nb = 1.4\nm_uf = 40.0\nm_ur = 40.0\n"
        "k_sf = 2e4\nk_sr = 2e4\nk_tf = 2e5\nk_tr = 2e5\n"
    )
    data = synthesize_frequency(ROT.parameters, "H_v", np.geomspace(0.5, 200.0, 12), 0.01, 1)
    return {
        "device": [device_to_toml(EHA), device_to_toml(ROT), device_to_toml(rotary)],
        "machine": [machine],
        "vehicle": [quarter, half],
        "record": [record_to_csv(sine(0.01, 2.0, 0.05, 1e-3))],
        "measurement": [frequency_data_to_csv(data)],
        "value": ["200 kN/m", "2e5", "0.2 N/mm", "inf N/m", "1.5e3 kg/s^2"],
    }


def _one_input(reader: Callable[[str], object], kind: str) -> Callable[[bytes], None]:
    def test(data: bytes) -> None:
        text = _text(data)
        try:
            if text is None:
                _through_a_file(data, kind)
            else:
                reader(text)
        except InputError as error:
            message = str(error)
            if "\n" in message or not message:
                raise AssertionError(f"not one line: {message!r}") from None

    return test


def main() -> None:
    """Fuzz the reader named by the first argument (or ``all``, in turn)."""
    if len(sys.argv) < 2 or sys.argv[1] not in (*READERS, "all"):
        sys.exit(f"usage: fuzz_readers.py {{{','.join(READERS)},all}} [libFuzzer options]")
    kinds = list(READERS) if sys.argv[1] == "all" else [sys.argv[1]]
    options = sys.argv[2:]
    if len(kinds) > 1:
        # libFuzzer runs one target per process: run each in a child.
        import subprocess

        for kind in kinds:
            print(f"fuzzing {kind}", flush=True)
            subprocess.run([sys.executable, __file__, kind, *options], check=True)
        return
    kind = kinds[0]
    corpus = Path(tempfile.mkdtemp(prefix=f"emdamper-fuzz-{kind}-"))
    for i, seed in enumerate(_seeds()[kind]):
        (corpus / f"seed{i}").write_text(seed)
    atheris.Setup([sys.argv[0], *options, str(corpus)], _one_input(READERS[kind], kind))
    atheris.Fuzz()


if __name__ == "__main__":
    main()
