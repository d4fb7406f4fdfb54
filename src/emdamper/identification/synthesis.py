"""Synthetic test-rig data of a device, with seeded noise, to rehearse every fit.

* :func:`synthesize_frequency` — frequency-response samples with a complex
  relative error;
* :func:`synthesize_dyno` — damper-dynamometer records of the device's
  exact steady state;
* :func:`synthesize_record` — the device driven by any motion (a sweep,
  noise, a road), optionally with its machine's current and voltage;
* :func:`synthesize_electrical` — records of a device with its machine.

Every random number comes from the given seed or ``numpy.random.Generator``;
nothing uses NumPy's global random state.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from emdamper.device import Device, as_parameters
from emdamper.errors import InputError
from emdamper.identification.frequency_fit import FrequencyData
from emdamper.machine import Machine
from emdamper.network import Closure, evaluate
from emdamper.parameters import Parameters, validate_non_negative
from emdamper.simulation.absorber import simulate
from emdamper.simulation.dyno import dyno
from emdamper.simulation.signals import Record, random_generator

__all__ = [
    "noisy",
    "synthesize_dyno",
    "synthesize_electrical",
    "synthesize_frequency",
    "synthesize_record",
]

Array = NDArray[np.float64]


def synthesize_frequency(
    params: Parameters | Device,
    quantity: str,
    frequency_hz: ArrayLike,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    c_a: float = 0.0,
    closure: Closure = "free-end",
) -> FrequencyData:
    """Frequency-response data of a device, with seeded relative noise.

    Each sample is ``H (1 + noise (n_1 + j n_2) / sqrt(2))`` with standard
    normal ``n_1``, ``n_2``: a complex error of relative RMS ``noise``.

    Parameters
    ----------
    params : Parameters or Device
        The device.
    quantity : {"H_v", "c_t", "H_a"}
        The transfer function measured.
    frequency_hz : array_like
        Frequencies [Hz], each > 0.
    noise : float
        Relative RMS of the complex error [-].
    seed : int, Generator or None
        Seed of the noise.
    c_a : float
        Damping-law gain [N s/m] of ``c_t``.
    closure : {"free-end", "machine"}
        Its closure.

    Returns
    -------
    FrequencyData
        The samples [N s/m or N/N], with ``sigma`` when ``noise > 0``.

    """
    params = as_parameters(params)
    noise = float(validate_non_negative("noise", noise, "-"))
    f = np.asarray(frequency_hz, dtype=float)
    clean = evaluate(params, quantity, 2j * np.pi * f, c_a, closure)  # type: ignore[arg-type]
    rng = random_generator(seed)
    error = (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / math.sqrt(2.0)
    sigma = noise * np.abs(clean) if noise > 0 else None
    return FrequencyData(f, clean * (1 + noise * error), quantity, c_a, closure, sigma)


def synthesize_dyno(
    params: Parameters | Device,
    amplitude: float,
    frequencies_hz: ArrayLike,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    cycles: int = 8,
    samples_per_cycle: int = 256,
) -> list[Record]:
    """Damper-dynamometer records of a device with seeded measurement noise.

    Each record holds ``cycles`` steady cycles of ``x = X sin(2 pi f t)``
    (:func:`emdamper.simulation.dyno.dyno`), with Gaussian noise of RMS ``noise``
    relative to each signal's RMS added to the displacement, the speed and
    the force.

    Parameters
    ----------
    params : Parameters or Device
        The device.
    amplitude : float
        Displacement amplitude ``X`` [m].
    frequencies_hz : array_like
        Test frequencies [Hz], one record each.
    noise : float
        Relative RMS noise [-] (0: exact records).
    seed : int, Generator or None
        Seed of the noise.
    cycles, samples_per_cycle : int
        Length and resolution of each record.

    Returns
    -------
    list of Record
        With ``velocity``, ``displacement`` and ``force``.

    """
    params = as_parameters(params)
    noise = float(validate_non_negative("noise", noise, "-"))
    rng = random_generator(seed)
    test = dyno(params, amplitude, frequencies_hz, samples_per_cycle=samples_per_cycle)
    records = []
    for frequency, loop in zip(test.frequency_hz, test.loops, strict=True):
        period = 1.0 / frequency
        pieces = {
            k: np.concatenate([v[:-1]] * cycles + [v[-1:]]) for k, v in loop.items() if k != "time"
        }
        t = np.arange(pieces["force"].size) * (period / samples_per_cycle)
        records.append(
            Record(
                t,
                noisy(pieces["velocity"], noise, rng),
                noisy(pieces["displacement"], noise, rng),
                None,
                noisy(pieces["force"], noise, rng),
            )
        )
    return records


def synthesize_record(
    params: Parameters | Device,
    motion: Record,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    machine: Machine | None = None,
    mode: str = "ideal",
    R_ext: float | None = None,
) -> Record:
    """A test-rig record of a device driven by any motion, with seeded noise.

    The device starts at rest; its force is simulated for the motion (and
    the motion's ``actuator_force``, when it has one), and Gaussian noise of
    RMS ``noise`` relative to each signal's RMS is added to the measured
    motion and force (not to the actuator force, a command known exactly).
    With a machine, its current and terminal voltage are measured too.

    Parameters
    ----------
    params : Parameters or Device
        The device (one, not a family).
    motion : Record
        The free end's ``velocity`` [m/s] or ``displacement`` [m], e.g.
        from :func:`emdamper.simulation.signals.band_limited_noise` or
        :func:`emdamper.simulation.signals.sweep`; its ``actuator_force`` [N] is the
        force command.
    noise : float
        Relative RMS noise [-].
    seed : int, Generator or None
        Seed of the noise.
    machine : Machine, optional
        The machine, for ``mode="current"`` or ``"shunt"``.
    mode : {"ideal", "current", "shunt"}
        As in :func:`emdamper.simulation.absorber.simulate`.
    R_ext : float, optional
        Shunt resistance [ohm].

    Returns
    -------
    Record
        The motion as given (noisy) with ``force`` [N], and with a machine
        ``current`` [A] and ``voltage`` [V].

    """
    params = as_parameters(params)
    noise = float(validate_non_negative("noise", noise, "-"))
    if params.shape != ():
        raise InputError("synthesize_record takes one device, not a family")
    rng = random_generator(seed)
    run = simulate(
        params,
        motion.time,
        velocity=motion.velocity,
        displacement=None if motion.velocity is not None else motion.displacement,
        actuator_force=motion.actuator_force,
        machine=machine,
        mode=mode,
        R_ext=R_ext,
        energy=False,
        outputs=None if machine is not None else ["F"],
    )
    electrical = ("current", "voltage") if machine is not None else ()
    return Record(
        np.asarray(motion.time, dtype=float),
        noisy(motion.velocity, noise, rng),
        noisy(motion.displacement, noise, rng),
        None if motion.actuator_force is None else np.asarray(motion.actuator_force, float),
        *(noisy(run.signals[name], noise, rng) for name in ("F", *electrical)),
    )


def synthesize_electrical(
    params: Parameters | Device,
    machine: Machine,
    motion: Record,
    command: Array | None = None,
    mode: str = "current",
    R_ext: float | None = None,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
) -> Record:
    """A test-rig record of a device with its machine, with seeded noise.

    Parameters
    ----------
    params : Parameters or Device
        The device.
    machine : Machine
        Its machine.
    motion : Record
        The free end's motion.
    command : numpy.ndarray, optional
        Force command [N] of the current loop (``mode="current"``).
    mode : {"current", "shunt"}
        As in :func:`~emdamper.identification.electrical_fit.fit_electrical`.
    R_ext : float, optional
        Shunt resistance [ohm].
    noise : float
        Relative RMS noise [-] on the motion, force, current and voltage.
    seed : int, Generator or None
        Seed of the noise.

    Returns
    -------
    Record
        With ``force`` [N], ``current`` [A] and ``voltage`` [V].

    """
    # The command drives the current loop; the record holds what is measured.
    params = as_parameters(params)
    driven = Record(motion.time, motion.velocity, motion.displacement, command)
    record = synthesize_record(params, driven, noise, seed, machine, mode, R_ext)
    return replace(record, actuator_force=None)


def noisy(
    values: ArrayLike | None, noise: float, rng: np.random.Generator
) -> NDArray[np.float64] | None:
    """``values`` plus Gaussian noise of RMS ``noise`` times their RMS.

    Parameters
    ----------
    values : array_like or None
        A signal [its unit]; None stays None.
    noise : float
        Relative RMS of the noise [-].
    rng : numpy.random.Generator
        The source of the noise.

    Returns
    -------
    numpy.ndarray or None
        The noisy signal [its unit].

    """
    if values is None:
        return None
    values = np.asarray(values, dtype=float)
    scale = noise * math.sqrt(float(np.mean(values**2)))
    return np.asarray(values + scale * rng.standard_normal(values.shape))
