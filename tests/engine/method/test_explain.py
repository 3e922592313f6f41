"""The tooltip equations state the paper's formulas with the engine's own numbers."""

from __future__ import annotations

import pytest

from engine.demos import demo_names, load_demo
from engine.method.emphasis import emphasize, emphasize_channel
from engine.method.explain import number, shape_key_explanation, site_equations, site_explanation
from engine.model.curves import Channel
from engine.model.settings import EmphasisSettings


def _last_number(line: str) -> float:
    return float(line.rsplit("=", 1)[1])


def test_paper_fig7_anticipation_reads_like_the_issue_example() -> None:
    result = emphasize(load_demo("arch-and-spread"))
    site = next(s for s in result.sites if s.object == "waist" and s.kind == "anticipation")
    channel = result.channel("waist", "x").original
    time_line, angle_line = site_equations(channel, site, result.motion.settings_for("waist"))
    assert time_line == "T_p = t_i + (t_{i+1} - t_i)/2 * t_rate = 0 + 16/2 * 0.5 = 4"
    assert angle_line == "Theta_p = theta_i - (theta_{i+1} - theta_i)/2 * a_rate = 0 - (-10)/2 * 0.5 = 2.5"


def test_turn_and_reaction_equations() -> None:
    channel = Channel.make([0, 16, 32], [0, -10, 0])
    em = emphasize_channel(channel, EmphasisSettings(t_rate=0.5, a_rate=0.5), "waist", "x")
    by_kind = {s.kind: s for s in em.sites}
    settings = EmphasisSettings(t_rate=0.5, a_rate=0.5)
    t_line, a_line = site_equations(channel, by_kind["turn"], settings)
    assert t_line == "T_t = t_i = 16"
    assert a_line.endswith("= -10 + (-10 - (0 + 0)/2)/2 * 0.5 = -12.5")
    t_line, a_line = site_equations(channel, by_kind["reaction"], settings)
    assert t_line == "T_r = t_i - (t_i - t_{i-1})/2 * t_rate = 32 - 16/2 * 0.5 = 28"
    assert a_line.endswith("= 0 + 10/2 * 0.5 = 2.5")
    text = site_explanation(channel, by_kind["reaction"], settings)
    assert text.splitlines()[0].startswith("reaction")
    assert "key i = 2 at frame 32" in text


def test_shared_interval_shows_the_capped_factor() -> None:
    # A start followed directly by a stop share one interval; at t_rate 1 both are capped.
    channel = Channel.make([0, 10], [0, 20])
    settings = EmphasisSettings(t_rate=1.0, a_rate=0.5)
    em = emphasize_channel(channel, settings)
    ant = next(s for s in em.sites if s.kind == "anticipation")
    t_line, _ = site_equations(channel, ant, settings)
    assert "min(t_rate, 0.95)" in t_line
    assert _last_number(t_line) == pytest.approx(ant.time)


@pytest.mark.parametrize("name", demo_names())
def test_every_site_equation_ends_in_the_engine_value(name: str) -> None:
    result = emphasize(load_demo(name))
    assert result.sites, "every demo shows some emphasis"
    for site in result.sites:
        channel = result.channel(site.object, site.axis).original
        t_line, a_line = site_equations(channel, site, result.motion.settings_for(site.object))
        assert _last_number(t_line) == pytest.approx(site.time, abs=1e-3 * max(1, abs(site.time)))
        assert _last_number(a_line) == pytest.approx(site.angle, abs=1e-3 * max(1, abs(site.angle)))


def test_shape_key_equation_for_the_punch() -> None:
    result = emphasize(load_demo("punch"))
    shape = result.shapes["upper_arm_r"]
    key = shape.keys[1]
    text = shape_key_explanation(result, key)
    line = text.splitlines()[2]
    assert line.startswith("size_i = 1 + |theta_i - theta_{i-1}|/(t_i - t_{i-1}) * Check * rate = 1 + |")
    assert _last_number(line) == pytest.approx(key.size, abs=1e-3)
    assert "size_0 = 1" in shape_key_explanation(result, shape.keys[0])


def test_switched_off_squash_says_so() -> None:
    motion = load_demo("punch")
    motion = motion.with_settings(motion.settings.updated(squash=False))
    result = emphasize(motion)
    squashed = [k for s in result.shapes.values() for k in s.keys[1:-1] if k.check < 0]
    assert squashed
    assert "switched off" in shape_key_explanation(result, squashed[0])


def test_number_formatting() -> None:
    assert number(4.0) == "4"
    assert number(-0.0) == "0"
    assert number(2.5) == "2.5"
    assert number(1 / 3) == "0.3333"


def test_size_samples_match_the_sampler() -> None:
    from engine.method.emphasis import sample
    from engine.method.explain import size_samples

    result = emphasize(load_demo("punch"))
    frames = [0.0, 4.0, 8.0, 12.5, 16.0, 24.0]
    sampled = sample(result, frames)
    index = result.motion.skeleton.index("upper_arm_r")
    assert list(size_samples(result, "upper_arm_r", frames)) == pytest.approx(list(sampled.size[:, index]))
    assert size_samples(result, "upper_arm_r", frames)[2] != pytest.approx(1.0)
    assert list(size_samples(result, "head", frames)) == [1.0] * 6


@pytest.mark.parametrize("name", demo_names())
def test_key_sizes_are_the_size_samples_at_the_size_keys_bit_for_bit(name: str) -> None:
    from engine.method.explain import key_sizes, size_samples

    motion = load_demo(name)
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.03))
    first = motion.skeleton.names[1]
    motion = motion.with_override(first, motion.settings_for(first).updated(shape_rate=0.0))
    result = emphasize(motion)
    objects = list(result.shapes)
    assert objects
    for obj, sizes in zip(objects, key_sizes(result, objects), strict=True):
        times = result.shapes[obj].curve.times
        assert sizes.tobytes() == size_samples(result, obj, times).tobytes()
    assert key_sizes(result, []) == []


def test_key_sizes_evaluate_where_the_key_values_are_not_exact(monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    import engine.method.explain as explain

    result = emphasize(load_demo("punch").with_settings(EmphasisSettings(shape_rate=0.02)))
    objects = list(result.shapes)[:3]
    calls: list[str] = []
    real = explain.size_samples
    monkeypatch.setattr(explain, "values_at_own_keys", lambda packed: np.zeros(packed.count, dtype=bool))
    monkeypatch.setattr(explain, "size_samples", lambda r, obj, q: (calls.append(obj), real(r, obj, q))[1])
    sizes = explain.key_sizes(result, objects)
    assert calls == objects
    for obj, row in zip(objects, sizes, strict=True):
        assert row.tobytes() == real(result, obj, result.shapes[obj].curve.times).tobytes()
