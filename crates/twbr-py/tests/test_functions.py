"""Every function of twbr.Model against the twbr command line's JSON (the same Rust code
through another door: equal to the last bit), the exact linearization against central
differences, and the batch rules."""

import json

import numpy as np
import pytest

import twbr
from tests.conftest import Cli

# Robots with inputs and rolling contact, a coin without inputs, the guide's double
# pendulum (no inputs, no constraints).
MODELS = [
    "flexible_twbr",
    "rigid_twbr",
    "flexible_twbr_rolling",
    "rolling_disc",
    "double_pendulum",
]


def states(m: twbr.Model, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    q = rng.uniform(-0.6, 0.6, (n, m.nq))
    qr = rng.uniform(-1.0, 1.0, (n, m.nk))
    return q, qr


def test_models_and_their_descriptions_are_the_clis(cli: Cli) -> None:
    listed = cli("models", "--json")
    assert twbr.models() == [d["name"] for d in listed]
    for d in listed:
        m = twbr.Model(d["name"])
        assert m.title == d["title"]
        for ours, theirs in [
            (m.coordinates, d["coordinates"]),
            (m.quasi_velocities, d["quasi_velocities"]),
            (m.inputs, d["inputs"]),
        ]:
            assert [(s.name, s.unit, s.meaning) for s in ours] == [
                (s["name"], s["unit"], s["meaning"]) for s in theirs
            ]
        assert [(p.name, p.unit, p.meaning, p.default) for p in m.parameters] == [
            (p["name"], p["unit"], p["meaning"], p["default"]) for p in d["parameters"]
        ]
        assert m.defaults == {p["name"]: p["default"] for p in d["parameters"]}
        assert m.state_names == [s.name for s in m.coordinates + m.quasi_velocities]
        assert (m.nq, m.nk, m.nu, m.nx) == (
            len(d["coordinates"]),
            len(d["quasi_velocities"]),
            len(d["inputs"]),
            len(d["coordinates"]) + len(d["quasi_velocities"]),
        )


@pytest.mark.parametrize("name", MODELS)
def test_m_f_se_equal_twbr_eval(name: str, cli: Cli, rng: np.random.Generator) -> None:
    m = twbr.Model(name)
    q, qr = states(m, rng, 6)
    k = {"k": 35.0} if "k" in m.defaults else {}
    lines = "\n".join(
        json.dumps({"q": list(a), "qr_dot": list(b), "params": k}) for a, b in zip(q, qr)
    )
    want = cli("eval", "--model", name, "--batch", stdin=lines, lines=True)
    p = k or None
    mm, f, se = m.mass_matrix(q, p), m.forces(q, qr, p), m.input_matrix(q, p)
    assert mm.shape == (6, m.nk, m.nk) and f.shape == (6, m.nk) and se.shape == (6, m.nk, m.nu)
    for i, w in enumerate(want):
        np.testing.assert_array_equal(mm[i], np.array(w["m"]))
        np.testing.assert_array_equal(f[i], np.array(w["f"]))
        np.testing.assert_array_equal(se[i], np.array(w["se"]).reshape(m.nk, m.nu))


@pytest.mark.parametrize("name", MODELS)
def test_linearize_equals_twbr_linearize(name: str, cli: Cli, rng: np.random.Generator) -> None:
    m = twbr.Model(name)
    q, qr = states(m, rng, 1)
    u = rng.uniform(-0.5, 0.5, m.nu)

    def text(v: np.ndarray) -> str:
        return ",".join(repr(float(x)) for x in v)

    args = ["--model", name, "--q", text(q[0]), "--qr-dot", text(qr[0])]
    if m.nu:
        args += ["--u", text(u)]
    want = cli("linearize", *args)
    a, b = m.linearize(np.concatenate([q[0], qr[0]]), u)
    assert want["state"] == m.state_names
    np.testing.assert_array_equal(a, np.array(want["a"]))
    np.testing.assert_array_equal(b, np.array(want["b"]).reshape(m.nx, m.nu))


@pytest.mark.parametrize("name", MODELS)
def test_linearize_is_the_derivative_of_state_derivative(
    name: str, rng: np.random.Generator
) -> None:
    """The exact A, B against central differences of the Python-evaluated x_dot (batched:
    every perturbed state in one call)."""
    m = twbr.Model(name)
    q, qr = states(m, rng, 3)
    x = np.concatenate([q, qr], axis=1)
    u = rng.uniform(-0.5, 0.5, (3, m.nu))
    a, b = m.linearize(x, u)
    h = 1e-6
    eye = np.eye(m.nx) * h
    xp = x[:, None, :] + eye  # (3, nx, nx): row j perturbs entry j
    xm = x[:, None, :] - eye
    uu = np.repeat(u[:, None, :], m.nx, axis=1)
    fd_a = (m.state_derivative(xp, uu) - m.state_derivative(xm, uu)) / (2 * h)
    np.testing.assert_allclose(a, np.swapaxes(fd_a, 1, 2), rtol=1e-6, atol=1e-6)
    if m.nu:
        eu = np.eye(m.nu) * h
        xx = np.repeat(x[:, None, :], m.nu, axis=1)
        fd_b = (
            m.state_derivative(xx, u[:, None, :] + eu) - m.state_derivative(xx, u[:, None, :] - eu)
        ) / (2 * h)
        np.testing.assert_allclose(b, np.swapaxes(fd_b, 1, 2), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("name", MODELS)
def test_state_derivative_solves_the_equations(name: str, rng: np.random.Generator) -> None:
    m = twbr.Model(name)
    q, qr = states(m, rng, 5)
    u = rng.uniform(-1.0, 1.0, (5, m.nu))
    xd = m.state_derivative(np.concatenate([q, qr], axis=1), u)
    mm, f, se, st = (
        m.mass_matrix(q),
        m.forces(q, qr),
        m.input_matrix(q),
        m.velocity_map(q),
    )
    qdd = np.linalg.solve(mm, (f + np.einsum("bij,bj->bi", se, u))[..., None])[..., 0]
    np.testing.assert_allclose(xd[:, m.nq :], qdd, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(
        xd[:, : m.nq], np.einsum("bij,bj->bi", st, qr), rtol=1e-13, atol=1e-13
    )
    e = m.energy(q, qr)
    np.testing.assert_allclose(
        e["kinetic"], 0.5 * np.einsum("bi,bij,bj->b", qr, mm, qr), rtol=1e-10
    )
    np.testing.assert_allclose(e["total"], e["kinetic"] + e["potential"])


def test_contact_forces_equal_twbr_contact(cli: Cli) -> None:
    m = twbr.Model("flexible_twbr_rolling")
    q = [0.0, 0.0, 0.1, 0.05, 0.02, 0.0, 0.0]
    qr = [1.5, 0.8, 0.0, 0.0]
    u = [0.2, -0.1]
    want = cli(
        "contact",
        "--model",
        m.name,
        "--q",
        ",".join(map(str, q)),
        "--qr-dot",
        ",".join(map(str, qr)),
        "--u",
        ",".join(map(str, u)),
    )
    got = m.contact_forces(q + qr, u)
    assert m.wheels == [w["name"] for w in want["wheels"]]
    for row, w in zip(got, want["wheels"]):
        assert list(row[:3]) == [w["normal"], w["longitudinal"], w["lateral"]]
    with pytest.raises(ValueError, match="has no contact forces"):
        twbr.Model("double_pendulum").contact_forces([0.0] * 4)


def test_body_poses_have_one_pose_per_body() -> None:
    m = twbr.Model("rigid_twbr")
    p = m.body_poses(np.zeros((2, m.nq)))
    assert p["positions"].shape == (2, len(m.bodies), 3)
    assert p["rotations"].shape == (2, len(m.bodies), 3, 3)
    assert p["contacts"].shape == (2, len(m.wheels), 3)
    np.testing.assert_allclose(p["rotations"][0, 0] @ p["rotations"][0, 0].T, np.eye(3), atol=1e-14)


def test_any_batch_shape_and_one_row_for_all(rng: np.random.Generator) -> None:
    m = twbr.Model("flexible_twbr")
    q = rng.uniform(-0.5, 0.5, (2, 3, m.nq))
    qr = rng.uniform(-1, 1, m.nk)  # one row for all six
    f = m.forces(q, qr)
    assert f.shape == (2, 3, m.nk)
    np.testing.assert_array_equal(f[1, 2], m.forces(q[1, 2], qr))
    assert m.mass_matrix(q[0, 0]).shape == (m.nk, m.nk)
    assert m.mass_matrix(q[0, :0]).shape == (0, m.nk, m.nk)
    # A list works too, and a large batch (spread over the cores) equals row by row.
    big = rng.uniform(-0.5, 0.5, (3000, m.nx))
    xd = m.state_derivative(big, [0.1, 0.2])
    for i in (0, 1234, 2999):
        np.testing.assert_array_equal(xd[i], m.state_derivative(list(big[i]), [0.1, 0.2]))


@pytest.mark.parametrize("name", ["flexible_twbr", "double_pendulum"])
def test_one_state_equals_its_row_of_a_batch(name: str, rng: np.random.Generator) -> None:
    """One state as a 1-D float64 array (the fast path of an unbatched call) gives the
    numbers of its row in a batch, and so do the forms the fast path leaves to the
    general one (a list, another dtype); a strided view is read as it is."""
    m = twbr.Model(name)
    x = np.concatenate([rng.uniform(-0.5, 0.5, (3, m.nq)), rng.uniform(-1, 1, (3, m.nk))], 1)
    u = rng.uniform(-1, 1, (3, m.nu))
    xd = m.state_derivative(x, u)
    a, b = m.linearize(x, u)
    mm = m.mass_matrix(x[:, : m.nq])
    se = m.input_matrix(x[:, : m.nq])
    st = m.velocity_map(x[:, : m.nq])
    wide = np.zeros((m.nx, 2))
    wide[:, 0] = x[1]
    for form in (x[1], list(x[1]), wide[:, 0]):
        one = m.state_derivative(form, u[1])
        assert one.shape == (m.nx,) and one.dtype == np.float64
        np.testing.assert_array_equal(one, xd[1])
        a1, b1 = m.linearize(form, u[1])
        assert a1.shape == (m.nx, m.nx) and b1.shape == (m.nx, m.nu)
        np.testing.assert_array_equal(a1, a[1])
        np.testing.assert_array_equal(b1, b[1])
    x32 = x[1].astype(np.float32)
    np.testing.assert_array_equal(
        m.state_derivative(x32, u[1]), m.state_derivative(x32.astype(np.float64), u[1])
    )
    q1 = x[1, : m.nq]
    np.testing.assert_array_equal(m.mass_matrix(q1), mm[1])
    np.testing.assert_array_equal(m.input_matrix(q1), se[1])
    np.testing.assert_array_equal(m.velocity_map(q1), st[1])
    np.testing.assert_array_equal(m.mass_matrix(list(q1)), mm[1])
    f = m.forces(x[:, : m.nq], x[:, m.nq :])
    np.testing.assert_array_equal(m.forces(q1, x[1, m.nq :]), f[1])
    np.testing.assert_array_equal(m.forces(list(q1), x[1, m.nq :]), f[1])
    # Without u: zero inputs.
    np.testing.assert_array_equal(
        m.state_derivative(x[1]), m.state_derivative(x[1], np.zeros(m.nu))
    )
    # The errors of one state are the general path's.
    bad = x[1].copy()
    bad[1] = np.inf
    with pytest.raises(
        ValueError, match=r"^state_derivative: x\[1\] = inf is not a finite number$"
    ):
        m.state_derivative(bad, u[1])
    with pytest.raises(ValueError, match=r"^linearize: x\[1\] = inf is not a finite number$"):
        m.linearize(bad, u[1])
    with pytest.raises(ValueError, match=r"^mass_matrix: q\[1\] = inf is not a finite number$"):
        m.mass_matrix(bad[: m.nq])
    with pytest.raises(ValueError, match=r"^forces: q\[1\] = inf is not a finite number$"):
        m.forces(bad[: m.nq], x[1, m.nq :])
    with pytest.raises(ValueError, match=r"x needs"):
        m.state_derivative(x[1, :-1], u[1])


def test_parameters_by_name_and_per_row(rng: np.random.Generator) -> None:
    m = twbr.Model("rigid_twbr")
    q = rng.uniform(-0.5, 0.5, (4, m.nq))
    masses = np.array([1.0, 2.0, 3.0, 4.0])
    batched = m.mass_matrix(q, {"m_b": masses})
    for i in range(4):
        np.testing.assert_array_equal(batched[i], m.mass_matrix(q[i], {"m_b": masses[i]}))
    vec = np.array([[p.default for p in m.parameters]] * 4)
    vec[:, [p.name for p in m.parameters].index("m_b")] = masses
    np.testing.assert_array_equal(m.mass_matrix(q, vec), batched)
    assert not np.array_equal(batched[0], batched[1])


def test_bad_inputs_are_value_errors_with_the_clis_messages() -> None:
    m = twbr.Model("flexible_twbr")
    with pytest.raises(
        ValueError,
        match=r"unknown model 'nope'; known models: double_pendulum, flexible_twbr,",
    ):
        twbr.Model("nope")
    with pytest.raises(ValueError, match=r"q needs 7 numbers \(x,y,alpha,.*got shape \(3, 5\)"):
        m.mass_matrix(np.zeros((3, 5)))
    with pytest.raises(
        ValueError,
        match=r"unknown parameter 'kk' for model flexible_twbr; valid names: m_b1",
    ):
        m.mass_matrix(np.zeros(7), {"kk": 1.0})
    with pytest.raises(ValueError, match=r"parameter m_b1 must be positive .*got -1"):
        m.mass_matrix(np.zeros(7), {"m_b1": -1.0})
    with pytest.raises(ValueError, match=r"qr_dot has batch shape \(3,\) but q has \(2,\)"):
        m.forces(np.zeros((2, 7)), np.zeros((3, 4)))
    with pytest.raises(
        ValueError,
        match=r"state_derivative: row 1: x\[3\] = NaN is not a finite number",
    ):
        m.state_derivative(np.array([[0.0] * 11, [0, 0, 0, np.nan] + [0.0] * 7]))
    with pytest.raises(ValueError, match="not an array of numbers"):
        m.mass_matrix("abc")
    with pytest.raises(ValueError, match=r"u needs 2 numbers"):
        m.state_derivative(np.zeros(11), [1.0])


def test_results_that_are_not_finite_are_model_errors() -> None:
    m = twbr.Model("flexible_twbr")
    q = np.zeros((3, 7))
    big = {"m_b1": np.array([10.0, 10.0, 1e308]), "h_b1": np.array([0.5, 0.5, 1e308])}
    with pytest.raises(
        twbr.ModelError,
        match=r"mass_matrix: row 2: m\[\d\]\[\d\] = (inf|NaN) is not finite",
    ):
        m.mass_matrix(q, big)
    with pytest.raises(twbr.ModelError, match=r"state_derivative: row 2: "):
        m.state_derivative(np.zeros((3, 11)), None, big)
    assert issubclass(twbr.ModelError, Exception) and not issubclass(twbr.ModelError, ValueError)
