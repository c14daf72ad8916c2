"""Presets: records of mentor_trainer/presets.yaml, checked on load, each one runnable."""

import math

import pytest
import yaml

import mentor_envs  # noqa: F401  (registers the navigation ids)
from mentor_trainer import MENTOR
from mentor_trainer.presets import (
    PRESET_DESCRIPTIONS,
    PRESET_ENV_KWARGS,
    PRESET_GENERATIONS,
    PRESETS,
    PRESETS_FILE,
    THESIS_PRESET_OF_ENV,
    TUNED_PRESET_OF_ENV,
    get_preset,
    load_presets,
    make_config,
    preset_records,
    resolve_preset,
)

SHIPPED = load_presets()


def write_presets(tmp_path, change):
    """The shipped file's records, changed by ``change(data)``, written to a file of their own."""
    data = yaml.safe_load(PRESETS_FILE.read_text(encoding="utf-8"))
    change(data)
    path = tmp_path / "presets.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", list(SHIPPED))
def test_every_preset_runs_a_generation_on_its_env(name):
    preset = SHIPPED[name]
    model = MENTOR(preset.env or "CartPole-v1", preset=name, population_size=8, n_workers=0, seed=0)
    try:
        assert model.config == make_config(name, population_size=8, n_workers=0)
        assert model.env_kwargs == (preset.env_kwargs or {})
        model.learn(n_generations=1)
        assert model.generation == 1 and model.num_timesteps > 0
        assert model.best_genome is not None
    finally:
        model.close()


def test_the_lookup_gives_the_files_record_as_a_copy():
    for name, record in SHIPPED.items():
        assert get_preset(name) == record
    assert get_preset(None) == SHIPPED["default"]
    for family in ("thesis", "tuned"):
        for record in SHIPPED.values():
            if record.family == family:
                assert get_preset(family, record.env) == record
    assert preset_records() == SHIPPED
    mine = get_preset("tuned-ugv")
    mine.hyperparameters["population_size"] = 3
    mine.env_kwargs["rotate_range"].append(0.0)
    assert get_preset("tuned-ugv") == SHIPPED["tuned-ugv"]
    with pytest.raises(ValueError, match="preset must be one of"):
        get_preset("thesis-ugb")
    with pytest.raises(ValueError, match="preset 'tuned' is defined for"):
        get_preset("tuned", "CartPole-v0")


def test_the_compatibility_tables_are_views_of_the_files_records():
    assert list(PRESETS) == list(SHIPPED) and "default" in PRESETS
    assert dict(PRESETS) == {name: p.hyperparameters for name, p in SHIPPED.items()}
    assert dict(PRESET_ENV_KWARGS) == {name: p.env_kwargs for name, p in SHIPPED.items() if p.env_kwargs is not None}
    assert dict(PRESET_GENERATIONS) == {name: p.generations for name, p in SHIPPED.items() if p.generations}
    assert all(PRESET_DESCRIPTIONS[name] for name in SHIPPED)
    for family, of_env in (("thesis", THESIS_PRESET_OF_ENV), ("tuned", TUNED_PRESET_OF_ENV)):
        assert dict(of_env) == {p.env: name for name, p in SHIPPED.items() if p.family == family}
        for env_id, name in of_env.items():
            assert resolve_preset(family, env_id) == name


def test_a_changed_file_gives_changed_presets(tmp_path):
    def change(data):
        data["thesis-ugv"]["hyperparameters"]["population_size"] = 64
        data["mine"] = {"description": "A preset of my own.", "hyperparameters": {"hidden_alpha": 2}}

    presets = load_presets(write_presets(tmp_path, change))
    assert presets["thesis-ugv"].hyperparameters["population_size"] == 64
    # An integer for a float field loads as that float.
    assert presets["mine"].hyperparameters == {"hidden_alpha": 2.0}
    assert type(presets["mine"].hyperparameters["hidden_alpha"]) is float
    assert presets["mine"].env is presets["mine"].generations is presets["mine"].env_kwargs is None


def test_floats_load_bit_exact():
    # Written with all their digits, the file's floats are the floats meant.
    assert PRESETS["tuned-ugv"]["refinement_fraction"] == 1 / 3
    assert PRESET_ENV_KWARGS["tuned-ugv"]["rotate_range"] == [-math.pi / 2, math.pi / 2]


def test_the_tables_are_read_only():
    PRESETS["tuned-ugv"]["population_size"] = 3
    PRESET_ENV_KWARGS["tuned-ugv"]["rotate_range"].append(0.0)
    assert make_config("tuned-ugv").population_size == SHIPPED["tuned-ugv"].hyperparameters["population_size"]
    assert len(PRESET_ENV_KWARGS["tuned-ugv"]["rotate_range"]) == 2
    with pytest.raises(TypeError):
        PRESETS["mine"] = {}
    with pytest.raises(TypeError):
        PRESET_GENERATIONS["tuned-ugv"] = 1


def _set(name, *keys_and_value):
    *keys, value = keys_and_value

    def change(data):
        record = data[name]
        for key in keys[:-1]:
            record = record[key]
        record[keys[-1]] = value

    return change


def _delete(name, key):
    def change(data):
        del data[name][key]

    return change


@pytest.mark.parametrize(
    ("change", "preset", "field"),
    [
        (_set("thesis-ugv", "hyperparameter", {}), "thesis-ugv", "unknown field 'hyperparameter'"),
        (_set("thesis-ugv", "hyperparameters", "population_sise", 10), "thesis-ugv",
         "unknown hyperparameter 'population_sise'"),
        (_set("tuned-pendulum", "hyperparameters", "population_size", "500"), "tuned-pendulum",
         "'population_size' must be an integer"),
        (_set("tuned-pendulum", "hyperparameters", "population_size", 50.0), "tuned-pendulum",
         "'population_size' must be an integer"),
        (_set("tuned-pendulum", "hyperparameters", "tournament_size", True), "tuned-pendulum",
         "'tournament_size' must be an integer"),
        # YAML reads 1e-3 (no decimal point) as a string.
        (_set("default", "hyperparameters", "weight_mutation_power", "1e-3"), "default",
         "'weight_mutation_power' must be a number"),
        (_set("default", "hyperparameters", "activation_options", ["tanh", 1]), "default",
         "'activation_options' must be a list of strings"),
        (_set("default", "hyperparameters", "validation_scenarios", 3), "default",
         "'validation_scenarios' must be a string or null"),
        (_set("thesis-swarm", "hyperparameters", "crossover_prob", 1.5), "thesis-swarm", "crossover_prob"),
        (_set("thesis-swarm", "generations", 0), "thesis-swarm", "'generations' must be an integer >= 1"),
        (_set("thesis-swarm", "generations", "50"), "thesis-swarm", "'generations' must be an integer >= 1"),
        (_set("thesis-swarm", "env_kwargs", ["include_pose"]), "thesis-swarm", "'env_kwargs' must be a mapping"),
        (_set("thesis-swarm", "family", "best"), "thesis-swarm", "'family' must be one of"),
        (_delete("tuned-ugv", "env"), "tuned-ugv", "'family'"),
        (_set("tuned-swarm", "env", "mentor/UGVNavigation-v0"), "tuned-swarm",
         "'family': 'tuned-ugv' is already the 'tuned' preset"),
        (_set("tuned-swarm", "env", ""), "tuned-swarm", "'env' must be an env id"),
        (_delete("tuned-swarm", "description"), "tuned-swarm", "missing field 'description'"),
        (_set("tuned-swarm", "description", " "), "tuned-swarm", "'description' must be a non-empty string"),
        (_delete("tuned-swarm", "hyperparameters"), "tuned-swarm", "missing field 'hyperparameters'"),
        (_set("tuned-swarm", "hyperparameters", ["population_size"]), "tuned-swarm",
         "'hyperparameters' must be a mapping"),
        (_set("tuned-solar", "objectives", "tasks"), "tuned-solar", "'objectives' must be a list of names"),
        (_set("tuned-solar", "constraints", [""]), "tuned-solar", "'constraints' must be a list of names"),
        (_set("tuned-solar", "schedule", "triple"), "tuned-solar", "'schedule' must be one of"),
        (_set("tuned-lunarlander", "quick_generations", 0), "tuned-lunarlander",
         "'quick_generations' must be an integer >= 1"),
    ],
)
def test_a_bad_record_is_refused_naming_the_preset_and_the_field(tmp_path, change, preset, field):
    path = write_presets(tmp_path, change)
    with pytest.raises(ValueError) as caught:
        load_presets(path)
    message = str(caught.value)
    assert f"preset {preset!r}" in message and field in message, message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("- default\n", "maps preset names"),
        ("mine:\n  description: x\n  hyperparameters: {}\n", "'default'"),
        ("default:\n  description: x\n  hyperparameters: {}\ntuned:\n  description: x\n  hyperparameters: {}\n",
         "'tuned'"),
        ("default:\n  description: x\n  hyperparameters: {}\nempty: null\n", "preset 'empty' must be a mapping"),
    ],
)
def test_a_bad_file_is_refused(tmp_path, text, expected):
    path = tmp_path / "presets.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError, match=expected):
        load_presets(path)


def test_loading_runs_no_code(tmp_path):
    path = tmp_path / "presets.yaml"
    path.write_text("default: !!python/object/apply:os.system ['echo unsafe']\n", encoding="utf-8")
    with pytest.raises(yaml.YAMLError):
        load_presets(path)


def test_an_unknown_preset_name_is_refused():
    with pytest.raises(ValueError, match="preset must be one of"):
        make_config("thesis-ugb")


def test_a_preset_says_what_it_optimises_and_the_arguments_win():

    model = MENTOR("mentor/SolarExploration-v0", preset="tuned", population_size=4, n_workers=0)
    assert [o.name for o in model.objectives] == ["tasks", "map"]
    assert [c.name for c in model.constraints] == ["constraint_violation"]
    assert model.schedule == "single"
    model.close()
    mine = MENTOR("mentor/SolarExploration-v0", preset="tuned", objectives=["tasks"], constraints=[],
                  schedule="single", population_size=4, n_workers=0)
    assert ([o.name for o in mine.objectives], mine.constraints, mine.schedule) == (["tasks"], [], "single")
    mine.close()
    plain = MENTOR("CartPole-v1", population_size=4, n_workers=0)
    assert ([o.name for o in plain.objectives], plain.constraints, plain.schedule) == (["return"], [], "single")


def test_the_multi_schedule_selects_on_every_objective_all_run():
    from mentor_trainer.method.objectives import GenerationRecord
    from mentor_trainer.run.schedule import StageSchedule

    class Shorter:  # a second objective that disagrees with the return
        name, info_keys, needs_transitions = "shorter", (), False

        def __call__(self, record: GenerationRecord):
            return -record.per_genome_mean(record.lengths)

    stages = {}
    for schedule in ("dual", "multi"):
        model = MENTOR("CartPole-v1", schedule=schedule, objectives=["return", Shorter()], population_size=8,
                       n_workers=0, seed=0, stage1_fraction=0.5)
        model.learn(n_generations=4)
        stages[schedule] = [h["stage"] for h in model.history]
    assert stages["dual"][-1] == 2 and stages["multi"] == [1, 1, 1, 1]
    assert StageSchedule(False, 0.5, all_objectives=True).multi_objective
    assert not StageSchedule(True, 0.5, stage=2).multi_objective
    with pytest.raises(ValueError, match="schedule='multi' needs at least two objectives"):
        MENTOR("CartPole-v1", schedule="multi", n_workers=0)
