"""Model files: clear errors for bad files, no unpickling, atomic saves, navigation settings travel with a model."""

import json
import zipfile

import numpy as np
import pytest

from mentor_trainer import MENTOR
from mentor_trainer.serialization import FORMAT_VERSION
from tests.models import small_model


def test_bad_files_give_clear_errors(tmp_path):
    model = small_model()
    model.learn(n_generations=1)
    good = model.save(tmp_path / "good.zip")

    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ValueError, match="truncated|not a MENTOR"):
        MENTOR.load(truncated)

    foreign = tmp_path / "foreign.zip"
    with zipfile.ZipFile(foreign, "w") as z:
        z.writestr("data", "{}")
    with pytest.raises(ValueError, match="not a MENTOR"):
        MENTOR.load(foreign)

    newer = tmp_path / "newer.zip"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(newer, "w") as dst:
        payload = json.loads(src.read("mentor.json"))
        payload["format_version"] = FORMAT_VERSION + 1
        dst.writestr("mentor.json", json.dumps(payload))
        dst.writestr("arrays.npz", src.read("arrays.npz"))
    with pytest.raises(ValueError, match="newer"):
        MENTOR.load(newer)

    with pytest.raises(ValueError, match="spaces"):
        MENTOR.load(good, env="Acrobot-v1")
    with pytest.raises(FileNotFoundError):
        MENTOR.load(tmp_path / "missing.zip")


def test_loading_never_unpickles(tmp_path):
    """An object array (which only pickle can restore) in the file is refused."""
    import io

    model = small_model()
    model.learn(n_generations=1)
    good = model.save(tmp_path / "good.zip")
    evil = tmp_path / "evil.zip"
    buffer = io.BytesIO()
    np.savez(buffer, **{"population/keys": np.array([object()], dtype=object)})
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(evil, "w") as dst:
        dst.writestr("mentor.json", src.read("mentor.json"))
        dst.writestr("arrays.npz", buffer.getvalue())
    with pytest.raises(ValueError, match="non-numeric|damaged"):
        MENTOR.load(evil)


def test_save_is_atomic(tmp_path, monkeypatch):
    """A save that fails half-way leaves the previous file intact and no temp file."""
    model = small_model()
    model.learn(n_generations=1)
    path = model.save(tmp_path / "model.zip")
    before = path.read_bytes()

    import mentor_trainer.serialization as serialization

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(serialization.json, "dumps", boom)
    with pytest.raises(RuntimeError):
        model.save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["model.zip"]


def test_navigation_action_ranges_travel_with_the_saved_model(tmp_path):
    import mentor_envs  # noqa: F401  (registers the navigation ids)

    ranges = {"rotate_range": [-1.5708, 1.5708], "translate_range": [0.01, 0.04]}
    model = MENTOR("mentor/SwarmNavigation-v0", preset="thesis-swarm", population_size=4, episodes_per_genome=2,
                   top_extra_episodes=1, n_workers=0, seed=0, env_kwargs=ranges)
    model.learn(n_generations=1)
    loaded = MENTOR.load(model.save(tmp_path / "narrow.zip"))
    assert loaded.env_kwargs == {"include_pose": False, **ranges}
    np.testing.assert_allclose(loaded.get_env().action_space.high, [1.5708, 0.04], rtol=1e-6)


def test_a_saved_navigation_model_loads_in_a_script_that_never_imported_mentor_envs(tmp_path):
    import subprocess
    import sys

    import mentor_envs  # noqa: F401  (this process trains it)

    path = tmp_path / "swarm.zip"
    model = MENTOR("mentor/SwarmNavigation-v0", preset="thesis-swarm", population_size=4, n_workers=0)
    model.save(path)
    model.close()
    code = (
        "import sys\n"
        "from mentor_trainer import MENTOR\n"
        "assert 'mentor_envs' not in sys.modules\n"
        f"model = MENTOR.load({str(path)!r})\n"
        "print(model.env_id, model.predict(model.observation_space.sample())[0].shape)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["mentor/SwarmNavigation-v0", "(2,)"]
