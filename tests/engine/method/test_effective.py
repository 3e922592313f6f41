"""Effective sites: at rates 0 no site claims emphasis; with rates every site moves its point."""

from __future__ import annotations

import numpy as np

from engine.demos import load_demo
from engine.method.effective import original_at, site_displacement
from engine.method.emphasis import SITE_KINDS, emphasize
from engine.model.curves import PackedCurves


def test_at_rates_zero_no_site_is_effective() -> None:
    for name in ("arch-and-spread", "punch"):
        motion = load_demo(name)
        result = emphasize(motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0)))
        assert len(result.sites) > 0  # the classification still finds the turns
        assert not result.site_effective.any()
        assert result.site_kinds_by_object(effective_only=True) == {}
        assert result.site_kinds_by_object() != {}
        for obj, axis in result.keys:
            arrays = result.site_arrays(obj, axis)
            assert arrays.effective is not None and not arrays.effective.any()


def test_with_rates_every_site_is_effective() -> None:
    for name in ("arch-and-spread", "punch"):
        motion = load_demo(name)
        result = emphasize(motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5)))
        assert result.site_effective.size > 0 and result.site_effective.all()
        assert result.site_kinds_by_object(effective_only=True) == result.site_kinds_by_object()


def test_a_delay_alone_is_effective_and_a_turn_alone_is_not() -> None:
    # t_rate > 0, a_rate 0: anticipation and reaction points hold the key's angle for a while,
    # which moves the curve (it starts later); turns stay on their keys.
    motion = load_demo("arch-and-spread")
    result = emphasize(motion.with_settings(motion.settings.updated(t_rate=0.6, a_rate=0.0)))
    kinds = np.array([SITE_KINDS.index(s.kind) for s in result.sites])
    assert result.site_effective[kinds != 1].all() and (kinds != 1).any()
    assert not result.site_effective[kinds == 1].any()


def test_original_at_matches_evaluate() -> None:
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.5, 2.0, 12))
    values = rng.normal(0.0, 20.0, 12)
    curves = PackedCurves(times, values, np.array([0, 12]))
    segment = np.arange(11)
    query = times[:-1] + rng.uniform(0.0, 1.0, 11) * np.diff(times)
    for method in ("pchip", "linear"):
        expected = curves.evaluate(query, method)[0][np.arange(11)]
        np.testing.assert_allclose(original_at(curves, segment, query, method), expected, atol=1e-9)


def test_displacement_of_a_turn_is_its_key_move() -> None:
    curves = PackedCurves(np.array([0.0, 10.0, 20.0]), np.array([0.0, 30.0, 0.0]), np.array([0, 3]))
    d = site_displacement(curves, np.array([0]), np.array([1], dtype=np.int8), np.array([1]),
                          np.array([10.0]), np.array([37.5]))
    assert d.tolist() == [7.5]


def test_a_rate_steps_reuse_the_angles_under_the_sites_and_give_the_full_flags(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import engine.incremental.work as work_module
    from engine.method.emphasis import emphasize_after

    calls: list[int] = []
    bases = work_module.site_bases
    monkeypatch.setattr(work_module, "site_bases", lambda *a: (calls.append(1), bases(*a))[1])
    motion = load_demo("punch")
    previous = emphasize(motion)
    _ = previous.site_effective
    assert calls == [1]
    # a_rate 0 makes every site ineffective, then effective again: the flags follow the
    # rate while the angles under the sites are reused; t_rate moves the sites' times.
    reused = []
    for settings in ({"a_rate": 0.7}, {"a_rate": 0.3}, {"a_rate": 0.0}, {"t_rate": 0.9}, {"a_rate": 0.9},
                     {"t_rate": 0.1}, {"a_rate": 0.2}):
        motion = motion.with_settings(motion.settings.updated(**settings))
        calls.clear()
        result = emphasize_after(motion, previous)
        flags = result.site_effective
        same_times = np.array_equal(result.packed_sites.time, previous.packed_sites.time)
        assert len(calls) == (0 if same_times else 1), settings
        reused.append(not calls)
        np.testing.assert_array_equal(flags, emphasize(motion).site_effective)
        previous = result
    assert reused == [True, True, True, False, True, False, True]
