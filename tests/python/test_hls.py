"""poise.hls from Python: cross-checked against numpy references written here, against the
`poise solve` command, and for views (no copies) and error messages."""

import itertools
import json

import numpy as np
import pytest

import poise
from poise import hls
from poise.hls import Level, Problem, Solver

RNG = np.random.default_rng(20140101)


def lexicographic_equalities(levels, n):
    """Reference for equality-only hierarchies: least squares level by level in the nullspace of
    the levels above (SVD), independent of the active-set solver."""
    x = np.zeros(n)
    Z = np.eye(n)
    for A, b in levels:
        AZ = A @ Z
        y = np.linalg.lstsq(AZ, b - A @ x, rcond=None)[0]
        x = x + Z @ y
        _, s, vt = np.linalg.svd(AZ)
        rank = int(np.sum(s > 1e-10 * max(1.0, s[0]))) if s.size else 0
        Z = Z @ vt[rank:].T
    return x


def test_equality_hierarchies_match_the_nullspace_reference():
    for trial in range(20):
        n = int(RNG.integers(3, 9))
        levels = []
        rows_left = n
        while rows_left > 0:
            rows = int(RNG.integers(1, rows_left + 1))
            # Some levels are rank deficient (repeated rows) or conflict with the ones above.
            A = RNG.standard_normal((rows, n))
            if rows > 1 and RNG.random() < 0.3:
                A[-1] = A[0]
            levels.append((A, RNG.standard_normal(rows)))
            rows_left -= rows
        levels.append((np.eye(n), np.zeros(n)))  # a unique solution
        problem = Problem(n, [Level(A, b, b) for A, b in levels])
        solver = Solver()
        assert solver.solve(problem) == hls.Status.optimal
        solution = solver.solution
        expected = lexicographic_equalities(levels, n)
        np.testing.assert_allclose(solution.x, expected, atol=1e-8, err_msg=f"trial {trial}")
        residuals = [np.linalg.norm(A @ expected - b) for A, b in levels]
        np.testing.assert_allclose(solution.level_violation, residuals, atol=1e-8)
        np.testing.assert_allclose(hls.level_violations(problem, solution.x), residuals, atol=1e-8)


def box_qp_by_enumeration(G, l, u, C, d):
    """min ||C x - d|| s.t. l <= G x <= u, by trying every assignment of each row to inactive,
    lower or upper (the optimum of a convex QP has one of them as its active set)."""
    best = None
    n = C.shape[1]
    for states in itertools.product((0, 1, 2), repeat=G.shape[0]):
        active = [i for i, s in enumerate(states) if s]
        E = G[active]
        e = np.array([l[i] if states[i] == 1 else u[i] for i in active])
        # KKT of the equality-constrained least squares.
        K = np.block([[C.T @ C, E.T], [E, np.zeros((len(active), len(active)))]])
        rhs = np.concatenate([C.T @ d, e])
        try:
            x = np.linalg.solve(K, rhs)[:n]
        except np.linalg.LinAlgError:
            continue
        g = G @ x
        if np.all(g >= l - 1e-9) and np.all(g <= u + 1e-9):
            cost = np.linalg.norm(C @ x - d)
            if best is None or cost < best[0] - 1e-12:
                best = (cost, x)
    return best


def test_inequalities_match_an_enumeration_of_active_sets():
    for trial in range(15):
        n = int(RNG.integers(2, 6))
        m = int(RNG.integers(1, 6))
        G = RNG.standard_normal((m, n))
        x0 = RNG.standard_normal(n)  # feasible point: level 0 is satisfiable
        l = G @ x0 - RNG.uniform(0.0, 0.5, m)
        u = G @ x0 + RNG.uniform(0.0, 0.5, m)
        C = RNG.standard_normal((n + 1, n))
        d = 3.0 * RNG.standard_normal(n + 1)  # pulls x out of the feasible region
        problem = Problem(n, [Level(G, l, u), Level(C, d, d)])
        solver = Solver()
        assert solver.solve(problem) == hls.Status.optimal
        cost, expected = box_qp_by_enumeration(G, l, u, C, d)
        solution = solver.solution
        assert solution.level_violation[0] < 1e-9
        np.testing.assert_allclose(solution.level_violation[1], cost, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(solution.x, expected, atol=1e-7, err_msg=f"trial {trial}")


def test_simple_bounds_and_the_analytic_optimum():
    # Level 0: x0 + x1 = 1 and the bound x0 >= 0.8; level 1: x small -> x = (0.8, 0.2).
    problem = Problem(2, [
        Level(np.array([[1.0, 1.0]]), [1.0], [1.0], bounds=([0], [0.8], [hls.inf])),
        Level(np.eye(2), np.zeros(2), np.zeros(2)),
    ])
    solver = Solver()
    assert solver.solve(problem) == hls.Status.optimal
    np.testing.assert_allclose(solver.solution.x, [0.8, 0.2], atol=1e-12)
    assert solver.solution.active[0].bounds == [hls.ActiveState.lower]
    assert solver.solution.active[0].general == [hls.ActiveState.equality]
    assert solver.solve_ms > 0.0


def test_levels_are_views_refilled_in_place_and_warm_started():
    n = 6
    G = RNG.standard_normal((4, n))
    problem = Problem(n, [
        Level(G, -np.ones(4), np.ones(4), bounds=(np.arange(n), -2 * np.ones(n), 2 * np.ones(n))),
        Level(RNG.standard_normal((n, n)), 5 * np.ones(n), 5 * np.ones(n)),
    ])
    level = problem.levels[1]
    A = level.A
    assert np.shares_memory(A, problem.levels[1].A)  # the same storage, not a copy
    solver = Solver()
    solver.solve(problem)
    cold = solver.solution

    # Refill in place: writing through the view changes the problem the solver sees.
    A *= 1.001
    level.lower[:] = 5.01
    level.upper[:] = 5.01
    assert problem.levels[1].A[0, 0] == A[0, 0]
    assert solver.solve(problem, warm=True) == hls.Status.optimal
    warm = solver.solution
    reference = Solver()
    reference.solve(problem)
    np.testing.assert_allclose(warm.x, reference.solution.x, atol=1e-9)
    assert warm.iterations <= reference.solution.iterations
    assert not np.allclose(warm.x, cold.x)
    # A Solution is Python's own copy: the next solve does not change it.
    assert np.allclose(cold.x, cold.x.copy())
    # Warm start from a given solution, or from x / active set guesses.
    assert solver.solve(problem, warm=reference.solution) == hls.Status.optimal
    np.testing.assert_allclose(solver.solution.x, reference.solution.x, atol=1e-9)
    solver.solve(problem, x=reference.solution.x, active=reference.solution.active)
    np.testing.assert_allclose(solver.solution.x, reference.solution.x, atol=1e-9)


def test_assigning_another_shape_is_refused():
    problem = Problem(2, [Level(np.eye(2), np.zeros(2), np.ones(2))])
    problem.levels[0].A = np.full((2, 2), 3.0)  # same shape: copied in
    assert problem.levels[0].A[1, 0] == 3.0
    with pytest.raises(ValueError, match=r"Level.A: expected shape \(2, 2\), got \(3, 2\)"):
        problem.levels[0].A = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"Level.lower: expected shape \(2,\), got \(1,\)"):
        problem.levels[0].lower = np.zeros(1)


def test_options_and_the_iteration_cap():
    n = 8
    G = RNG.standard_normal((12, n))
    problem = Problem(n, [Level(G, -0.1 * np.ones(12), 0.1 * np.ones(12)),
                          Level(np.eye(n), 10 * np.ones(n), 10 * np.ones(n))])
    free = Solver()
    free.solve(problem)
    assert free.solution.iterations > 1
    capped = Solver(hls.Options(max_iterations=1))
    assert capped.options.max_iterations == 1
    assert capped.solve(problem) == hls.Status.iteration_limit
    assert capped.solution.status == hls.Status.iteration_limit
    assert str(hls.Status.iteration_limit) == "iteration limit" or "iteration" in str(
        hls.Status.iteration_limit)
    with pytest.raises(AttributeError):
        hls.Options(max_iteration=3)  # misspelt


def test_problem_errors_carry_the_library_messages():
    with pytest.raises(ValueError) as error:
        Problem(2, [Level(np.eye(2), [0.0, 2.0], [1.0, 1.0])])
    assert str(error.value) == ("hls::Problem: level 0, general row 1: field 'lower' (2) > "
                                "field 'upper' (1), expected lower <= upper")
    with pytest.raises(ValueError, match="field 'bounds.index' is 5, expected 0 <= index < 2"):
        Problem(2, [Level(bounds=([5], [0.0], [1.0]))])
    with pytest.raises(ValueError, match="lower and upper"):
        Level(np.eye(2), [0.0, 0.0])


def test_files_round_trip_and_match_poise_solve(tmp_path, poise_cli, source_dir):
    example = source_dir / "examples" / "hierarchy.json"
    file = hls.read_problem_file(str(example))
    solver = Solver()
    solver.solve(file.problem)
    cli = poise_cli("solve", "--cold", example, check=True)
    report = json.loads(cli.stdout.splitlines()[0])
    np.testing.assert_allclose(solver.solution.x, report["x"], atol=1e-12)
    assert report["iterations"] == solver.solution.iterations

    # Written from Python (both formats), read back by Python and by `poise solve`.
    out = hls.ProblemFile(file.problem, solution=solver.solution.x, description="from python")
    for name in ("copy.json", "copy.dat"):
        hls.write_problem_file(str(tmp_path / name), out)
        back = hls.read_problem_file(str(tmp_path / name))
        np.testing.assert_allclose(back.solution, solver.solution.x, atol=1e-12)
        assert back.problem.num_levels == file.problem.num_levels
        report = json.loads(poise_cli("solve", tmp_path / name, check=True).stdout)
        assert report["reference"]["max_abs_diff"] < 1e-9


def test_file_errors_are_the_commands_errors(tmp_path, poise_cli):
    bad = tmp_path / "bad.json"
    bad.write_text('{"variables": 2, "levels": [{"A": [[1, 2, 3]], "lower": [0], "upper": [1]}]}')
    cli = poise_cli("solve", bad)
    assert cli.returncode != 0
    with pytest.raises(ValueError) as error:
        hls.read_problem_file(str(bad))
    assert cli.stderr.strip() == "poise solve: " + str(error.value)
    with pytest.raises(RuntimeError, match="missing.json"):
        hls.read_problem_file(str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match="lexls"):
        hls.read_problem_file(str(bad), format="yaml")


def test_the_package_is_importable_as_modules():
    import poise.hls as module
    from poise.hls import Problem as P

    assert module is poise.hls and P is Problem
