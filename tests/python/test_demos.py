"""col.read_demos / write_demos: round trips, and damaged files and bad episodes
refused with the file, the episode and the field named (the C++ loader's rules)."""

import struct

import numpy as np
import pytest

import col
import point_mass


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        for k in ("obs", "action", "reward", "next_obs", "terminal", "truncated"):
            assert x[k].shape == y[k].shape, k
            assert np.array_equal(x[k], y[k]), k
        assert x["seed"] == y["seed"] and x["end"] == y["end"]


def test_col_env_record_round_trips(lander_demos, tmp_path):
    demos = col.read_demos(lander_demos)
    assert demos.header["env"]["name"] == "lunar-lander-continuous"
    assert demos.header["expert"] == "heuristic" and demos.header["source"] == "scripted"
    assert demos.header["seeds"] == [5, 6, 7]
    ep = demos[0]
    t = len(ep["reward"])
    assert ep["obs"].shape == (t, 8) and ep["obs"].dtype == np.float32
    assert ep["action"].shape == (t, 2) and ep["terminal"].dtype == np.bool_
    copy = tmp_path / "copy.pb"
    col.write_demos(copy, demos, env="lunar-lander-continuous", expert="heuristic")
    again = col.read_demos(copy)
    _same(demos, again)
    assert again.header["seeds"] == [5, 6, 7]


def test_python_env_demos_for_an_external_env(tmp_path):
    env = point_mass.PointMass()
    name = col.external_env_name(env)
    assert name == "external:point-mass:obs=4:act=2:low=-1:high=1:steps=40"
    episodes = point_mass.record(env, [0, 1, 2])
    path = tmp_path / "pm.pb"
    col.write_demos(path, episodes, env=name, expert="python")
    back = col.read_demos(path)
    assert back.header["env"]["name"] == name and back.header["env"]["max_episode_steps"] == 40
    for x, y in zip(episodes, back):
        assert np.array_equal(x["obs"].astype(np.float32), y["obs"])
        assert np.array_equal(x["reward"].astype(np.float32), y["reward"])
        assert y["episode_return"] == pytest.approx(float(np.sum(y["reward"])), rel=1e-5)


def _ep(t=5, obs_dim=8, act_dim=2):
    rng = np.random.default_rng(1)
    terminal = np.zeros(t, bool)
    terminal[-1] = True
    return {"obs": rng.normal(size=(t, obs_dim)).astype(np.float32),
            "action": rng.uniform(-1, 1, (t, act_dim)).astype(np.float32),
            "reward": rng.normal(size=t).astype(np.float32),
            "next_obs": rng.normal(size=(t, obs_dim)).astype(np.float32),
            "terminal": terminal, "truncated": np.zeros(t, bool), "seed": 3}


def test_write_refuses_bad_episodes_naming_episode_and_field(tmp_path):
    path = tmp_path / "bad.pb"
    env = "lunar-lander-continuous"
    bad = _ep()
    bad["action"] = np.zeros((5, 3), np.float32)
    with pytest.raises(ValueError, match=r"episode 1: action: shape \(5, 3\), expected \(5, 2\)"):
        col.write_demos(path, [_ep(), bad], env=env)
    bad = _ep()
    bad["reward"][2] = np.nan
    with pytest.raises(ValueError, match="episode 0: reward: value 2 is nan"):
        col.write_demos(path, [bad], env=env)
    bad = _ep()
    bad["terminal"][1] = True  # only the last step may end an episode
    with pytest.raises(ValueError, match=r"bad.pb: episode 0: terminal\[1\]"):
        col.write_demos(path, [bad], env=env)
    bad = _ep()
    del bad["next_obs"]
    with pytest.raises(ValueError, match="episode 0: missing field 'next_obs'"):
        col.write_demos(path, [bad], env=env)
    bad = _ep()
    bad["obs"] = bad["obs"].astype(object)
    with pytest.raises(TypeError, match="episode 0: obs"):
        col.write_demos(path, [bad], env=env)
    with pytest.raises(ValueError, match="end 'exploded'"):
        col.write_demos(path, [dict(_ep(), end="exploded")], env=env)
    with pytest.raises(KeyError, match="unknown environment"):
        col.write_demos(path, [_ep()], env="no-such-env")
    assert not path.exists()  # nothing was written


def _float_offset(data, value):
    at = data.find(struct.pack("<f", value))
    assert at > 0
    return at


def _fnv1a64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def _records(data):
    """(begin, end) of every record (size prefix and message) of a col.demos.v2
    file; its 8-byte checksum follows at end."""
    spans, at = [], 0
    while at < len(data):
        size, shift, p = 0, 0, at
        while True:
            b = data[p]
            p += 1
            size |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                break
        spans.append((at, p + size))
        at = p + size + 8
    return spans


def _with_checksums(data):
    """data with every record's checksum recomputed (as a writer that wrote
    those bytes would have)."""
    out = bytearray(data)
    for begin, end in _records(data):
        out[end:end + 8] = struct.pack("<Q", _fnv1a64(data[begin:end]))
    return bytes(out)


def test_damaged_files_raise_naming_file_episode_and_field(lander_demos, tmp_path):
    demos = col.read_demos(lander_demos)
    data = lander_demos.read_bytes()
    assert len(_records(data)) == 1 + len(demos)

    # A NaN in one observation value of episode 1, its checksum matching: the
    # validator names the field.
    nan = tmp_path / "nan.pb"
    at = _float_offset(data, float(demos[1]["obs"][0][0]))
    nan.write_bytes(_with_checksums(data[:at] + struct.pack("<f", float("nan")) + data[at + 4:]))
    with pytest.raises(ValueError, match=r"nan.pb: episode 1: obs\[0\] is nan"):
        col.read_demos(nan)

    # Four bytes zeroed in the middle of episode 1: the checksum does not match,
    # and nothing loads (damage is not a shorter file).
    zeroed = tmp_path / "zeroed.pb"
    begin, end = _records(data)[2]
    mid = (begin + end) // 2
    assert data[mid:mid + 4] != bytes(4)
    zeroed.write_bytes(data[:mid] + bytes(4) + data[mid + 4:])
    with pytest.raises(col.DataLossError, match="zeroed.pb: episode 1: checksum does not match"):
        col.read_demos(zeroed)

    # Cut inside episode 2: the complete episodes come back, with the loader's warning.
    cut = tmp_path / "cut.pb"
    cut.write_bytes(data[:len(data) - 100])
    with pytest.warns(RuntimeWarning, match="truncated"):
        part = col.read_demos(cut)
    assert len(part) == 2
    _same(demos[:2], part)

    # Cut inside episode 0: nothing complete is DataLoss.
    short = tmp_path / "short.pb"
    short.write_bytes(data[:200])
    with pytest.raises(col.DataLossError, match="short.pb"):
        col.read_demos(short)

    empty = tmp_path / "empty.pb"
    empty.write_bytes(b"")
    with pytest.raises(col.DataLossError, match="empty.pb: file is empty"):
        col.read_demos(empty)
    junk = tmp_path / "junk.pb"
    junk.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match="junk.pb"):
        col.read_demos(junk)
    with pytest.raises(FileNotFoundError, match="missing.pb"):
        col.read_demos(tmp_path / "missing.pb")


def test_version1_files_without_checksums_still_load_with_a_warning(lander_demos, tmp_path):
    demos = col.read_demos(lander_demos)
    data = lander_demos.read_bytes()
    # The same records in the old framing: no checksums, format col.demos.v1 (as long).
    v1 = b"".join(data[b:e] for b, e in _records(data))
    assert v1.count(b"col.demos.v2") == 1
    old = tmp_path / "old.pb"
    old.write_bytes(v1.replace(b"col.demos.v2", b"col.demos.v1"))
    with pytest.warns(RuntimeWarning,
                      match="old.pb: format col.demos.v1: its records carry no checksum"):
        back = col.read_demos(old)
    _same(demos, back)
