"""How the engine splits a run into blocks, and the lean path for a family of devices."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from emdamper import ROT, Parameters
from emdamper.simulation import simulate
from emdamper.simulation.engine import segments


def test_blocks_of_one_row_each_share_their_boundary_sample():
    # 3 rows x 10 samples in blocks of about 4 samples (worked by hand): a
    # row at a time (4 // 10 rows fit), time blocks of 4 samples that share
    # their boundary sample, 3 steps of 27 done per block.
    blocks = list(segments(3, 10, size=4))
    expected_times = [slice(0, 4), slice(3, 7), slice(6, 10)]
    assert [b[1] for b in blocks] == expected_times * 3
    assert [b[0] for b in blocks] == [slice(r, r + 1) for r in range(3) for _ in range(3)]
    assert [b[2] for b in blocks] == pytest.approx([3 * k / 27 for k in range(1, 10)], rel=1e-15)


def test_short_rows_go_several_to_a_block():
    # 5 rows x 3 samples in blocks of about 7: 7 // 3 = 2 rows a block, the
    # whole record each, and the work done (2 steps a row) in tenths.
    blocks = list(segments(5, 3, size=7))
    assert [b[0] for b in blocks] == [slice(0, 2), slice(2, 4), slice(4, 5)]
    assert [b[1] for b in blocks] == [slice(0, 3)] * 3
    assert [b[2] for b in blocks] == pytest.approx([0.4, 0.8, 1.0], rel=1e-15)


def test_the_default_block_is_two_million_samples():
    blocks = list(segments(1, 4_000_001))
    assert [b[1] for b in blocks] == [
        slice(0, 2_000_000),
        slice(1_999_999, 3_999_999),
        slice(3_999_998, 4_000_001),
    ]
    assert blocks[-1][2] == 1.0
    # A record exactly one block long is one block.
    assert [b[1] for b in segments(2, 2_000_000)] == [slice(0, 2_000_000)] * 2


def test_the_smallest_blocks_step_one_sample_at_a_time():
    # Blocks of 2 samples (the fewest that hold a step), worked by hand: each
    # step its own block; a 2-sample record one block; 1 sample no run.
    assert [b[1] for b in segments(1, 5, size=2)] == [
        slice(0, 2),
        slice(1, 3),
        slice(2, 4),
        slice(3, 5),
    ]
    assert [b[1] for b in segments(1, 2, size=2)] == [slice(0, 2)]
    assert [b[1] for b in segments(3, 2, size=100)] == [slice(0, 2)]
    with pytest.raises(ValueError, match="at least two samples"):
        list(segments(1, 1))


@pytest.mark.parametrize(("batch", "samples", "size"), [(7, 11, 3), (4, 2, 100), (1, 2, 2)])
def test_blocks_cover_every_sample_of_every_row_once_per_step(batch, samples, size):
    steps = np.zeros((batch, samples - 1), dtype=int)
    done = []
    for rows, times, fraction in segments(batch, samples, size=size):
        steps[rows, times.start : times.stop - 1] += 1
        done.append(fraction)
    assert np.all(steps == 1)  # each step of each row in exactly one block
    assert done == sorted(done) and done[-1] == 1.0


def test_a_family_on_the_lean_path_is_each_device_on_the_full_path():
    # outputs=["F"] without energy takes the lean kernel, which reshapes the
    # output rows per device: a family of three against each device alone.
    family = Parameters(
        m_eq=np.array([2.0, 5.6, 20.0]), c_eq=250.0, c_1=math.inf, c_m=50.0, k_m=2e5
    )
    t = np.arange(3000) * 1e-4
    v = 0.1 * np.sin(2 * np.pi * 7 * t)
    lean = simulate(family, t, v, c_a=400.0, outputs=["F"], energy=False).signals["F"]
    assert lean.shape == (3, t.size)
    for i in range(3):
        alone = simulate(family[i], t, v, c_a=400.0).signals["F"]
        assert_allclose(lean[i], alone, rtol=1e-12, atol=1e-12 * np.max(np.abs(alone)))
    assert np.ptp(lean[0] - lean[2]) > 0
    one = simulate(ROT.parameters, t, v, outputs=["F"], energy=False).signals["F"]
    assert one.shape == (t.size,)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("force", 0.0, "force = 0.0 N is not allowed: force must be > 0, or inf for no limit"),
        ("force", -1.0, "force = -1.0 N is not allowed: force must be > 0, or inf for no limit"),
        ("power", 0.0, "power = 0.0 W is not allowed: power must be > 0, or inf for no limit"),
        ("coulomb", -0.5, "coulomb = -0.5 N is not allowed: coulomb must be finite and >= 0"),
        ("coulomb", math.inf, "coulomb = inf N is not allowed: coulomb must be finite and >= 0"),
        (
            "coulomb_speed",
            0.0,
            "coulomb_speed = 0.0 m/s is not allowed: coulomb_speed must be finite and > 0",
        ),
        (
            "coulomb_speed",
            math.inf,
            "coulomb_speed = inf m/s is not allowed: coulomb_speed must be finite and > 0",
        ),
    ],
)
def test_a_bad_limit_is_refused_with_its_unit_and_range(field, value, message):
    from emdamper import InputError
    from emdamper.simulation import Limits

    with pytest.raises(InputError) as raised:
        Limits(**{field: value})
    assert str(raised.value) == message


def test_limits_take_any_positive_size_and_infinity_for_none():
    from emdamper.simulation import Limits

    small = Limits(force=0.5, power=0.5, coulomb=0.0, coulomb_speed=0.5)
    assert (small.force, small.power, small.coulomb, small.coulomb_speed) == (0.5, 0.5, 0.0, 0.5)
    assert small.active
    none = Limits(force=math.inf, power=math.inf, coulomb=0.0)
    assert not none.active
    assert Limits(coulomb=0.1).active
