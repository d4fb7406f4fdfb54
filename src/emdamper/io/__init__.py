"""Every file emdamper reads or writes, one module per format.

* :mod:`emdamper.io.devices` — device TOML files (lumped or rotary, with units);
* :mod:`emdamper.io.machines` — machine TOML files;
* :mod:`emdamper.io.controllers` — controller TOML files (gain, signals, design);
* :mod:`emdamper.io.records` — CSV time records in and simulation results out;
* :mod:`emdamper.io.files` — the one reader of input files, atomic writes of
  files and output directories.
"""

from emdamper.io.devices import device_from_toml, device_to_toml, load_device, read_device
from emdamper.io.files import (
    check_output_directory,
    read_text,
    write_bytes,
    write_files,
    write_text,
)

__all__ = [
    "check_output_directory",
    "device_from_toml",
    "device_to_toml",
    "load_device",
    "read_device",
    "read_text",
    "write_bytes",
    "write_files",
    "write_text",
]
