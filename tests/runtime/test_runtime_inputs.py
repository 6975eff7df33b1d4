"""How the binding takes its inputs: any dtype, byte order and layout converted to native
float64 first; the points of a batch; masked arrays refused; finiteness of the used inputs."""
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from zmpkit import runtime

RNG = np.random.default_rng(5)
Q = np.column_stack([RNG.uniform(0.1, 0.9, 50), RNG.uniform(-0.9, -0.1, 50)])
DQ = RNG.uniform(-1, 1, (50, 2))
TAU = RNG.uniform(-1, 1, (50, 2))


def variants(a):
    """The same float64 values unaligned, big-endian, as a strided view, Fortran-ordered and
    as a negatively strided view; each must give the native answer."""
    wide = np.zeros((a.shape[0], 2 * a.shape[1]))
    wide[:, ::2] = a
    unaligned = np.zeros(a.size * 8 + 1, dtype=np.uint8)[1:].view(np.float64).reshape(a.shape)
    unaligned[...] = a
    assert not unaligned.flags.aligned
    return {
        "unaligned": unaligned,
        ">f8": a.astype(">f8"),
        "strided": wide[:, ::2],
        "fortran": np.asfortranarray(a),
        "negative strides": a[::-1].copy()[::-1],
    }


@pytest.mark.parametrize("kind", list(variants(Q)))
def test_any_layout_gives_the_native_answer(kind):
    leg = runtime.load("articulated")
    want = leg.forward_dynamics(Q, DQ, TAU)
    got = leg.forward_dynamics(variants(Q)[kind], variants(DQ)[kind], variants(TAU)[kind])
    assert_array_equal(got, want)
    assert_array_equal(leg.forward_dynamics(variants(Q)[kind][3], DQ[3], TAU[3]), want[3])


def test_float32_and_integer_inputs_are_converted():
    leg = runtime.load("articulated")
    q32 = Q.astype(np.float32)
    assert_array_equal(leg.zmp(q32, DQ, TAU), leg.zmp(q32.astype(float), DQ, TAU))
    ints = np.array([[1, -1], [2, 0]])
    assert_array_equal(leg.inverse_dynamics(ints, ints, ints), leg.inverse_dynamics(ints * 1.0, ints * 1.0, ints * 1.0))


def test_big_endian_non_finite_is_caught():
    q = Q.astype(">f8")
    q[7, 1] = np.nan
    with pytest.raises(ValueError, match="argument 'q' has a non-finite value at flat index 15"):
        runtime.load("articulated").zmp(q, DQ, TAU)


def test_masked_arrays_are_refused():
    leg = runtime.load("articulated")
    with pytest.raises(TypeError, match="argument 'tau' is a masked array"):
        leg.zmp(Q[0], DQ[0], np.ma.masked_array(TAU[0], mask=[True, False]))
    with pytest.raises(TypeError, match="argument 'q' is a masked array"):
        leg.zmp(np.ma.masked_array(Q), DQ, TAU)


def test_points_and_batches_of_size_one_ports():
    pm = runtime.load("point_mass")
    state = np.array([0.0, 0.3, 0.1, 0.0])
    one = pm.velocity_law(state, 0.5)
    assert isinstance(one, float)
    assert pm.velocity_law(state, [0.5]) == one  # 1-D of length 1 to a size-1 port: one point
    batch = pm.velocity_law(state[None], [[0.5]])  # a batch of one is (1, k)
    assert batch.shape == (1,) and batch[0] == one
    assert pm.velocity_law(state, [0.5, 0.5]).shape == (2,)  # 1-D of length N > 1: N points
    leg = runtime.load("articulated")
    assert leg.zmp(Q[:1], DQ[0], TAU[0]).shape == (1,)
    assert leg.forward_dynamics(Q[:1], DQ[0], TAU[0]).shape == (1, 2)
    assert leg.reduced_dynamics(Q[0], [0.01], -2.0).shape == (2,)


def test_batched_non_finite_is_located():
    q = Q.copy()
    q[5, 1] = np.inf
    with pytest.raises(ValueError, match="argument 'q' has a non-finite value at flat index 11"):
        runtime.load("articulated").forward_dynamics(q, DQ, TAU)
    tau = TAU.copy()
    tau[49, 0] = np.nan
    with pytest.raises(ValueError, match="argument 'tau' has a non-finite value at flat index 98"):
        runtime.load("articulated").forward_dynamics(Q, DQ, tau)


def test_finite_inputs_whose_sum_overflows_are_accepted():
    # the batch loop checks finiteness through the sum of the used inputs (generated/NAME.c):
    # finite values that overflow it are told apart from a non-finite one by a scan (the trunk's
    # position is finite at any finite angle, so only the input sum overflows)
    leg = runtime.load("articulated")
    q = Q.copy()
    q[:, 1] = 1.5e308  # every point's own sum, and the running sum, overflow
    q[7, 0] = 1.5e308
    batch = leg.trunk(q)
    assert np.all(np.isfinite(batch))
    assert_array_equal(batch, [leg.trunk(q[k]) for k in range(len(q))])
    q[9, 0] = np.nan
    with pytest.raises(ValueError, match="argument 'q' has a non-finite value at flat index 18"):
        leg.trunk(q)


def test_a_non_finite_output_is_an_error_naming_it_and_its_point():
    # finite inputs where a function is undefined (here the straight leg, theta1 = theta2, where the
    # ZMP's reduced dynamics are singular) or overflows: a ValueError, never a silent NaN or inf
    leg = runtime.load("articulated")
    with pytest.raises(ValueError, match=r"^articulated_zmp: output 'delta' is nan at these inputs"):
        leg.zmp(np.zeros(2), np.zeros(2), np.zeros(2))
    q, tau = Q.copy(), TAU.copy()
    q[5], tau[5] = 0.0, 0.0
    with pytest.raises(ValueError, match=r"^articulated_zmp: output 'delta' is nan at point 5:"):
        leg.zmp(q, DQ, tau)
    with pytest.raises(ValueError, match=r"output 'ddq' is (-)?inf at point 0"):
        leg.forward_dynamics(Q, DQ, np.full_like(TAU, 1.5e308))
    assert np.all(np.isfinite(leg.zmp(Q, DQ, TAU)))  # elsewhere defined, no error


def test_inputs_a_function_does_not_use_are_not_checked():
    # the articulated ZMP does not depend on dq (massless legs; manifest: used = [])
    entry = runtime.manifest()["models"]["articulated"]
    zmp = next(f for f in entry["functions"] if f["name"] == "zmp")
    assert next(p for p in zmp["inputs"] if p["name"] == "dq")["used"] == []
    leg = runtime.load("articulated")
    assert_array_equal(leg.zmp(Q, np.full((50, 2), np.nan), TAU), leg.zmp(Q, DQ, TAU))


WIDE = np.longdouble  # float128 on x86-64 Linux: numpy casts it to float64 only unsafely


def test_long_double_inputs_are_converted_like_any_real_dtype():
    """Issue 35 #13: long doubles (which numpy will not cast to float64 by its 'safe' rule) give the
    float64 answer, as points, batches, lists of long double scalars and size-1 ports."""
    leg = runtime.load("articulated")
    assert_array_equal(leg.forward_dynamics(Q.astype(WIDE), DQ.astype(WIDE), TAU), leg.forward_dynamics(Q, DQ, TAU))
    assert leg.zmp(np.array([0.3, -0.3], WIDE), np.zeros(2), [0.1, -0.2]) == leg.zmp([0.3, -0.3], [0, 0], [0.1, -0.2])
    assert leg.zmp([WIDE(0.3), WIDE(-0.3)], DQ[0], TAU[0]) == leg.zmp([0.3, -0.3], DQ[0], TAU[0])
    pm = runtime.load("point_mass")
    state = np.array([0.0, 0.3, 0.1, 0.0])
    assert pm.velocity_law(state.astype(WIDE), WIDE(0.5)) == pm.velocity_law(state, 0.5)


@pytest.mark.skipif(not np.isfinite(WIDE("1e400")), reason="long double is float64 here")
def test_a_long_double_beyond_float64_is_one_line_naming_the_argument():
    q = np.array([[0.3, -0.3], [0.3, -0.3]], WIDE)
    q[1, 1] = WIDE("1e400")
    with pytest.raises(ValueError) as info:
        runtime.load("articulated").zmp(q, DQ[:2], TAU[:2])
    assert str(info.value) == "articulated_zmp: argument 'q' has a value beyond float64's range at flat index 3 (1e+400)"


def test_long_doubles_keep_the_bindings_other_refusals():
    leg = runtime.load("articulated")
    with pytest.raises(TypeError, match="argument 'tau' is a masked array"):
        leg.zmp(Q[0], DQ[0], np.ma.masked_array(TAU[0].astype(WIDE), mask=[True, False]))
    with pytest.raises(TypeError, match="argument 'tau' must be real numbers"):
        leg.zmp(Q[0].astype(WIDE), DQ[0], TAU[0].astype(np.clongdouble))
    with pytest.raises(ValueError, match="argument 'q' has a non-finite value at flat index 1"):
        leg.zmp(np.array([0.3, np.nan], WIDE), DQ[0], TAU[0])


def test_the_controller_step_and_trunk_regularity_convert_long_doubles_too():
    from zmpkit.runtime.controller import Controller, trunk_regularity

    r = runtime.simulate("articulated_biped", steps=1)
    want = Controller("articulated_biped")(r.q[0], r.dq[0], 0.0)
    got = Controller("articulated_biped")(r.q[0].astype(WIDE), r.dq[0].astype(WIDE), WIDE(0.0))
    assert got[0] == want[0] and all(np.array_equal(a, b) for a, b in zip(got[1:], want[1:]))
    model = runtime.load("articulated_biped")
    assert trunk_regularity(model, r.q[0].astype(WIDE)) == trunk_regularity(model, r.q[0])
