"""Campus layouts and the scenario suites: deterministic, valid and JSON round-trips."""

from __future__ import annotations

import datetime
import json

import numpy as np
import pytest

from mentor_envs.solar.campus import (
    BUILTIN_SUITES,
    Campus,
    CampusScenario,
    CampusSuite,
    generate_campus,
)
from mentor_envs.solar.sun import SunTable
from mentor_envs.solar.weather import CloudField


def test_generation_is_deterministic_per_seed():
    a = CampusSuite.generate(2, 2, seed=7)
    b = CampusSuite.generate(2, 2, seed=7)
    c = CampusSuite.generate(2, 2, seed=8)
    assert a == b and a != c
    assert a.to_dict() == b.to_dict()


@pytest.mark.parametrize("name", BUILTIN_SUITES)
def test_builtin_suites_are_valid_and_round_trip_through_json(name, tmp_path):
    suite = CampusSuite.builtin(name)
    assert suite.name == name and len(suite) >= 6 and len(suite.campuses) >= 3
    again = CampusSuite.from_dict(json.loads(json.dumps(suite.to_dict())))
    assert again == suite and again.to_dict() == suite.to_dict()
    suite.save(tmp_path / "suite.json")
    assert CampusSuite.load(tmp_path / "suite.json") == suite
    assert [p.name for p in tmp_path.iterdir()] == ["suite.json"]
    for scenario in suite:
        campus = scenario.campus
        assert campus.latitude == 43.0 and campus.longitude == -78.8
        assert campus.clearance(np.array(scenario.start[:2]))[0] > 0.0
        tasks = campus.task_array
        assert len(tasks) and np.all(campus.clearance(tasks[:, :2]) >= tasks[:, 2])
        rects = campus.building_array
        for i in range(len(rects)):
            for j in range(i):
                apart = (rects[i, 0] >= rects[j, 2] or rects[j, 0] >= rects[i, 2]
                         or rects[i, 1] >= rects[j, 3] or rects[j, 1] >= rects[i, 3])
                assert apart
        assert 3 <= int(scenario.date[5:7]) <= 9


def test_train_and_unseen_differ_and_unseen_has_a_cloudy_day():
    train, unseen = CampusSuite.builtin("train-v0"), CampusSuite.builtin("unseen")
    assert not set(train.campuses) & set(unseen.campuses)
    assert not {s.date for s in train} >= {s.date for s in unseen}
    assert max(s.weather["cover"] for s in unseen) >= 0.8 > max(s.weather["cover"] for s in train)


def test_the_train_suite_covers_what_unseen_tests_and_validation_is_apart():
    train, validation, unseen = (CampusSuite.builtin(n) for n in ("train", "validation", "unseen"))
    assert not set(train.campuses) & set(unseen.campuses)
    assert not set(validation.campuses) & (set(unseen.campuses) | set(train.campuses))

    def days(suite):
        return [datetime.date.fromisoformat(s.date).timetuple().tm_yday for s in suite]

    # Calendar: the train suite reaches from before the unseen suite's first day to after its last.
    assert min(days(train)) <= min(days(unseen)) + 5 and max(days(train)) >= max(days(unseen)) - 5
    assert min(days(train)) <= 80 and max(days(train)) >= 260  # mid-March to late September
    # Weather: cloudy days (cover 0.85) in train and validation, as in unseen.
    for suite in (train, validation, unseen):
        assert max(s.weather["cover"] for s in suite) >= 0.85
    assert sum(s.weather["cover"] >= 0.85 for s in train) >= 3
    # Campuses: as dense and as tall as the unseen ones.
    buildings = [len(c.buildings) for c in train.campuses]
    assert max(buildings) >= max(len(c.buildings) for c in unseen.campuses)
    assert max(b[4] for c in train.campuses for b in c.buildings) >= 0.9 * max(
        b[4] for c in unseen.campuses for b in c.buildings)


def test_a_scenario_gives_its_sun_table_and_cloud_field():
    scenario = CampusSuite.builtin("train")[0]
    table = scenario.sun_table(days=1)
    assert isinstance(table, SunTable) and table.date.isoformat() == scenario.date
    field = scenario.cloud_field()
    assert isinstance(field, CloudField) and field.cover == scenario.weather["cover"]
    assert scenario.start_seconds == pytest.approx(3600.0 * scenario.start_hour)


def test_unknown_suite_is_refused_by_name():
    with pytest.raises(ValueError, match="'moon'"):
        CampusSuite.builtin("moon")


@pytest.mark.parametrize("kwargs, word", [
    ({"size": (0.0, 10.0)}, "size"), ({"buildings": ((5, 5, 4, 8, 10),)}, "buildings"),
    ({"buildings": ((5, 5, 8, 8, 10), (90, 90, 120, 95, 5))}, "inside the campus"),
    ({"tasks": ((6, 6, 3),), "buildings": ((5, 5, 8, 8, 10),)}, "tasks"),
    ({"latitude": 95.0}, "latitude"), ({"longitude": -200.0}, "longitude"),
])
def test_bad_campus_parameters_name_themselves(kwargs, word):
    args = {"size": (100.0, 100.0), **kwargs}
    with pytest.raises(ValueError, match=word):
        Campus(**args)


def test_bad_scenario_and_generator_parameters_name_themselves():
    campus = Campus((100.0, 100.0), buildings=((10, 10, 30, 30, 12),))
    with pytest.raises(ValueError, match="date"):
        CampusScenario(campus, "2026-02-30", 8.0, (50, 50, 0))
    with pytest.raises(ValueError, match="start_hour"):
        CampusScenario(campus, "2026-06-01", 24.0, (50, 50, 0))
    with pytest.raises(ValueError, match="start"):
        CampusScenario(campus, "2026-06-01", 8.0, (20, 20, 0))
    with pytest.raises(ValueError, match="cover"):
        CampusScenario(campus, "2026-06-01", 8.0, (50, 50, 0), {"seed": 1, "cover": 2.0})
    with pytest.raises(ValueError, match="n_buildings"):
        generate_campus(np.random.default_rng(0), size=(100.0, 100.0), n_buildings=40, n_tasks=0)
    with pytest.raises(ValueError, match="day_of_year"):
        CampusSuite.generate(1, 1, seed=0, day_of_year=(0, 400))
    with pytest.raises(ValueError, match="cloudy"):
        CampusSuite.generate(1, 1, seed=0, cloudy=(3,))
