"""Optimisation configs: every committed config parses; errors name the file and line."""

from __future__ import annotations

import pytest

from muybridge import REPO_ROOT
from muybridge.errors import ConfigError
from muybridge.experiments.config import EXPERIMENT_DIR, load_config, load_toml, merge
from muybridge.experiments.suite import experiment_names, load_experiment

CONFIGS = sorted(p for p in EXPERIMENT_DIR.glob("*.toml") if "optimise" in load_toml(p)[0])


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_committed_configs_parse(path):
    c = load_config(path)
    assert c.gait == "trot" and 0 < c.froude <= 4.5
    assert c.ge.population_size >= 2
    assert c.fitness.invalid in ("thesis", "graded")
    # the canonical table form reads back to an equal config (typed end to end)
    from muybridge.experiments.config import parse_config

    assert parse_config(c.to_dict(), source=c.source) == c


def test_committed_experiments_load():
    names = experiment_names()
    assert {"ch8-grammars", "ch8-dynamic-weights", "ch8-joint-freedom",
            "ch8-terrain"} <= set(names)
    for name in names:
        exp = load_experiment(name)
        assert exp.variants and exp.figures


def test_thesis_defaults_when_ge_is_silent(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('[optimise]\nname = "x"\ngrammar = "concatenating"\n'
                 'seed_gait = "data/seed/trot.gait"\n')
    c = load_config(p)
    # Table 8.1
    assert (c.ge.population_size, c.ge.generations, c.ge.elite_size, c.ge.tournament_size,
            c.ge.max_wraps, c.ge.max_init_depth) == (75, 50, 7, 3, 3, 10)
    assert (c.ge.crossover_probability, c.ge.mutation_probability) == (0.9, 0.02)
    w = c.fitness.weights
    assert (w.stride, w.duty, w.energy, w.distance, w.deviation, w.band, w.band_width) == (
        1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.15)
    assert c.fitness.invalid == "thesis" and c.verify.cycles == 10
    assert c.verify.tolerance == 0.15


@pytest.mark.parametrize("body, line, message", [
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n\n[sim]\ncycels = 3\n', 6,
     "unknown key 'cycels' in \\[sim\\]"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\nfroude = 9\n', 4, "froude"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[fitness]\nduty = -1\n', 5,
     "`duty` must lie in"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[grammar]\nfree = ["femur", "tail"]\n',
     5, "unknown entries: tail"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[ge]\npopulation_size = 75.0\n', 5,
     "`population_size` must be a whole number"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[ge]\npopulation_size = 1000000000000\n',
     5, "population_size` must lie in"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[sim]\ntimestep = nan\n', 5,
     "`timestep` must be finite"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[sim]\ntimestep = -0.1\n', 5,
     "`timestep` must lie in"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[fitness]\nenergy = inf\n', 5,
     "`energy` must be finite"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\nfroude = "fast"\n', 4,
     "`froude` must be a number"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[sim]\ncycles = 1e9\n', 5,
     "`cycles` must be a whole number"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[fitness]\ninvalid = "lenient"\n', 5,
     "invalid"),
    ('[optimise]\nname = "x"\n\ngrammar = "concatenating"\n[ge]\npopulation_size = 1\n', 6,
     "population_size"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[optimize]\n', 4, "unknown section"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[verify]\ncandidates = 0\n', 5,
     "candidates"),
    ('[optimise]\nname = "x"\ngrammar = "concatenating"\n[fitness]\nband_width = 1.5\n', 5,
     "band_width"),
])
def test_bad_configs_name_file_and_line(tmp_path, body, line, message):
    p = tmp_path / "bad.toml"
    p.write_text(body)
    with pytest.raises(ConfigError, match=message) as info:
        load_config(p)
    assert str(info.value).startswith(f"{p}:{line}: ")


def test_broken_toml_names_its_line(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('[optimise]\nname = "x"\ngrammar = = 3\n')
    with pytest.raises(ConfigError) as info:
        load_config(p)
    assert str(info.value).startswith(f"{p}:3: ")


def test_merge_lays_tables_over_tables():
    base = {"optimise": {"name": "a", "froude": 1.0}, "ge": {"seed": 1}}
    out = merge(base, {"optimise": {"froude": 2.0}, "fitness": {"distance": 3}})
    assert out == {"optimise": {"name": "a", "froude": 2.0}, "ge": {"seed": 1},
                   "fitness": {"distance": 3}}
    assert base["optimise"]["froude"] == 1.0  # not modified


def test_overrides_are_typed_replacements_and_change_the_key(tmp_path):
    c = load_config("trot-concatenating")
    small = c.with_ge(population_size=10, generations=2)
    assert small.ge.population_size == 10 and c.ge.population_size == 75
    assert small.key() != c.key()
    assert c.with_threads(1).key() == c.key()  # threads change no result
    with pytest.raises(ConfigError, match="population_size"):
        c.with_ge(population_size=10 ** 12)


def test_the_flight_component_keeps_older_runs_identities(tmp_path):
    # runs made before the flight component (results/finished) are found by their key: with
    # no flight weight a config's table and key carry no flight keys
    base = (REPO_ROOT / "data" / "experiments" / "trot-concatenating.toml").read_text()
    plain = load_config("trot-concatenating")
    assert "flight" not in plain.to_dict()["fitness"]
    zero, some = tmp_path / "zero.toml", tmp_path / "some.toml"
    zero.write_text(base.replace("[fitness]", "[fitness]\nflight = 0.0", 1))
    some.write_text(base.replace("[fitness]", "[fitness]\nflight = 0.2\nflight_hind = 0.2", 1))
    assert load_config(zero).key() == plain.key()
    flight = load_config(some)
    assert flight.key() != plain.key()
    assert flight.to_dict()["fitness"]["flight_hind"] == 0.2
    assert flight.fitness.weights.flight_fore == 0.27


def test_the_cadence_keeps_older_runs_identities_and_is_bounded(tmp_path):
    base = (REPO_ROOT / "data" / "experiments" / "trot-concatenating.toml").read_text()
    plain = load_config("trot-concatenating")
    assert plain.sim.cadence == 1.0 and "cadence" not in plain.to_dict()["sim"]
    one, quick = tmp_path / "one.toml", tmp_path / "quick.toml"
    one.write_text(base.replace("[sim]", "[sim]\ncadence = 1.0", 1))
    quick.write_text(base.replace("[sim]", "[sim]\ncadence = 1.1", 1))
    assert load_config(one).key() == plain.key()
    c = load_config(quick)
    assert c.sim.cadence == 1.1 and c.key() != plain.key()
    assert c.to_dict()["sim"]["cadence"] == 1.1
    bad = tmp_path / "bad.toml"
    bad.write_text(base.replace("[sim]", "[sim]\ncadence = 3.0", 1))
    with pytest.raises(ConfigError, match="cadence") as e:
        load_config(bad)
    assert e.value.line is not None
