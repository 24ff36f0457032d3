"""The shared policy file (docs/file_format.md): the bytes the C++ writer makes are the documented
layout (read here by an independent reader written from the document), a saved agent continues
exactly, files written by C++ alone and by lspi 0.1 load, and damaged files are refused with the
reason."""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest

import lspi
from lspi import _core
from lspi.tasks import make_environment

TYPES = {1: "<f8", 2: "<i8", 3: "<u8"}


def read_records(data: bytes) -> dict:
    """The documented layout, read independently of the library."""
    assert data[:8] == b"LSPIFILE"
    assert struct.unpack("<I", data[-4:])[0] == zlib.crc32(data[:-4])
    major, minor, count = struct.unpack_from("<IIQ", data, 8)
    pos, records = 24, {}
    for _ in range(count):
        (length,) = struct.unpack_from("<H", data, pos)
        name = data[pos + 2:pos + 2 + length].decode()
        pos += 2 + length
        kind, rank = data[pos], data[pos + 1]
        dims = struct.unpack_from(f"<{rank}Q", data, pos + 2)
        pos += 2 + 8 * rank
        n = int(np.prod(dims)) if rank else 1
        if kind == 4:
            records[name] = data[pos:pos + n].decode()
            pos += n
        else:
            records[name] = np.frombuffer(data, TYPES[kind], n, pos).reshape(dims) if rank else \
                np.frombuffer(data, TYPES[kind], 1, pos)[0]
            pos += 8 * n
    assert pos == len(data) - 4
    return {"major": major, "minor": minor, "records": records}


def write_records(records: dict, major: int = 1) -> bytes:
    """The documented layout, written independently (for crafted files)."""
    out = bytearray(b"LSPIFILE" + struct.pack("<IIQ", major, 0, len(records)))
    for name in sorted(records):
        value = records[name]
        out += struct.pack("<H", len(name.encode())) + name.encode()
        if isinstance(value, (str, bytes)):
            raw = value.encode() if isinstance(value, str) else value  # bytes: text that may not be UTF-8
            out += bytes([4, 1]) + struct.pack("<Q", len(raw)) + raw
            continue
        array = np.asarray(value)
        kind = {np.dtype("float64"): 1, np.dtype("int64"): 2, np.dtype("uint64"): 3}[array.dtype]
        out += bytes([kind, array.ndim]) + struct.pack(f"<{array.ndim}Q", *array.shape)
        out += array.astype(TYPES[kind]).tobytes()
    return bytes(out + struct.pack("<I", zlib.crc32(bytes(out))))


def learnt(cls=lspi.Aolspi, solver="sherman-morrison", **kwargs):
    env = make_environment("pendulum_swingup")
    if cls is lspi.Olspi:
        agent = cls([0.2, 50.0], grid=([-np.pi, -47], [np.pi, 47], [5, 5]), action_range=(-3, 3), seed=4,
                    solver=solver)
    elif cls is lspi.Oklspi:
        agent = cls([0.2, 50.0, 0.1], actions=[-3.0, 0.0, 3.0], seed=4, solver=solver)
    else:
        agent = cls([0.2, 50.0], action_range=(-3, 3), seed=4, solver=solver, **kwargs)
    agent.learn(env, 3, 41)  # 123 steps: a Sherman-Morrison term pending between solves
    return env, agent


def test_the_writer_makes_the_documented_layout(tmp_path):
    env, agent = learnt()
    agent.save(tmp_path / "a.lspi")
    parsed = read_records((tmp_path / "a.lspi").read_bytes())
    assert (parsed["major"], parsed["minor"]) == (1, 0)
    r = parsed["records"]
    assert r["format"] == "lspi-agent" and r["kind"] == "aolspi" and r["learning.solver"] == "sherman-morrison"
    np.testing.assert_array_equal(r["theta"], agent.theta)
    np.testing.assert_array_equal(r["dictionary.points"], agent.dictionary)
    np.testing.assert_array_equal(r["rng_state"], agent._agent.rng_state)
    assert r["steps"] == agent.steps and json.loads(r["python.config"]) == agent.config


@pytest.mark.parametrize("cls", [lspi.Olspi, lspi.Oklspi, lspi.Aolspi])
@pytest.mark.parametrize("solver", ["direct", "sherman-morrison"])
def test_a_loaded_agent_continues_exactly(cls, solver, tmp_path):
    env, agent = learnt(cls, solver)
    agent.save(tmp_path / "a.lspi")
    copy = lspi.load(tmp_path / "a.lspi")
    assert type(copy) is cls and copy.config == agent.config and copy.history == agent.history
    agent.learn(env, 2, 50)
    copy.learn(make_environment("pendulum_swingup"), 2, 50)
    np.testing.assert_array_equal(copy.theta, agent.theta)
    assert [h["total_reward"] for h in copy.history] == [h["total_reward"] for h in agent.history]


def test_a_file_written_by_cpp_alone_loads_with_its_configuration(tmp_path):
    env, agent = learnt(A_start="beta", M=3, mu0=0.4, sparsification="babel", p_e=0.5)
    _core.save_agent(agent._agent, str(tmp_path / "c.lspi"), {})  # no python.* records
    copy = lspi.load(tmp_path / "c.lspi")
    assert copy.config["M"] == 3 and copy.config["mu0"] == 0.4 and copy.config["sparsification"] == "babel"
    assert copy.config["p_e"] == 0.5 and copy.history == []
    np.testing.assert_array_equal(copy.theta, agent.theta)


def test_an_lspi_0_1_npz_file_still_loads(tmp_path):
    from test_corrupt_files import legacy_save

    env, agent = learnt()
    legacy_save(agent, tmp_path / "old.npz")
    copy = lspi.load(tmp_path / "old.npz")
    np.testing.assert_array_equal(copy.theta, agent.theta)
    copy.save(tmp_path / "new.lspi")  # the conversion docs/file_format.md gives
    np.testing.assert_array_equal(lspi.load(tmp_path / "new.lspi").theta, agent.theta)


def test_damaged_and_crafted_files_are_refused_with_the_reason(tmp_path):
    env, agent = learnt()
    path = tmp_path / "a.lspi"
    agent.save(path)
    good = path.read_bytes()
    records = read_records(good)["records"]

    def refused(data: bytes, reason: str) -> None:
        path.write_bytes(data)
        with pytest.raises(ValueError, match="not a valid lspi") as error:
            lspi.load(path)
        assert reason in str(error.value)

    refused(good[: len(good) // 2], "CRC-32")
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 1
    refused(bytes(flipped), "CRC-32")
    refused(write_records(records, major=2), "format version 2")
    refused(write_records({**records, "theta": np.zeros(agent.feature_count + 1)}), "theta")
    refused(write_records({**records, "A.stored": np.full((3, 3), 1.0)}), "A")
    refused(write_records({k: v for k, v in records.items() if k != "rng_state"}), "rng_state")
    refused(write_records({**records, "kind": "olspi"}), "invalid basis.")  # no such records for OLSPI
    refused(write_records({**records, "python.config": json.dumps({**agent.config, "gamma": 0.5})}),
            "does not describe")
    refused(write_records({**records, "python.class": "Olspi"}), "python.class")
    # A record this version does not know is ignored (minor versions only add records).
    path.write_bytes(write_records({**records, "future.record": "from lspi 1.1"}))
    np.testing.assert_array_equal(lspi.load(path).theta, agent.theta)
    with pytest.raises(ValueError, match="directory"):
        agent.save(tmp_path)


def test_a_small_file_claiming_a_huge_basis_is_refused_before_allocating(tmp_path):
    """The review's memory bomb: a 3 kB OLSPI file with 100 centres and 130 actions (13000
    features) next to a 2 x 2 A took 1.4 GB before it was refused."""
    agent = lspi.Olspi([0.2, 50.0], grid=([-np.pi, -47], [np.pi, 47], [1, 1]), actions=[-1.0, 1.0])
    path = tmp_path / "bomb.lspi"
    agent.save(path)
    records = read_records(path.read_bytes())["records"]
    records.update({"basis.centers": np.zeros((100, 2)), "actions.values": np.arange(130, dtype=np.float64)})
    path.write_bytes(write_records(records))
    with pytest.raises(ValueError, match="A: expected a 13000 x 13000 matrix"):
        lspi.load(path)
    records = read_records(write_records(records))["records"]
    config = json.loads(records["python.config"])
    config.pop("centers")
    config["grid"] = [[-1, -1], [1, 1], [65, 65]]  # the Python constructor would build 4225 centres
    agent.save(path)
    records = read_records(path.read_bytes())["records"]
    path.write_bytes(write_records({**records, "python.config": json.dumps(config)}))
    with pytest.raises(ValueError, match="python.config: unexpected grid"):
        lspi.load(path)


def test_text_that_is_not_utf8_and_bad_paths_are_refused_by_name(tmp_path):
    env, agent = learnt()
    path = tmp_path / "a.lspi"
    agent.save(path)
    records = read_records(path.read_bytes())["records"]
    path.write_bytes(write_records({**records, "future.x": b"\xff\xfe"}))
    with pytest.raises(ValueError, match="not UTF-8"):
        lspi.load(path)
    config = {k: v for k, v in json.loads(records["python.config"]).items() if k != "epsilon"}
    path.write_bytes(write_records({**records, "python.config": json.dumps(config)}))
    with pytest.raises(ValueError, match="missing epsilon"):
        lspi.load(path)
    agent.save(path)
    before = path.read_bytes()
    with pytest.raises(ValueError, match="NUL|null"):
        agent.save(str(path) + "\0.lspi")
    assert path.read_bytes() == before  # the file the NUL would have truncated the name to is intact
    with pytest.raises(ValueError, match="directory"):
        _core.load_agent(str(tmp_path))
    (tmp_path / "a.lspi.tmp").write_text("the user's own file")
    agent.save(path)  # a unique temporary name: the user's a.lspi.tmp is not touched
    assert (tmp_path / "a.lspi.tmp").read_text() == "the user's own file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.lspi", "a.lspi.tmp"]


def test_a_refused_population_learn_changes_nothing():
    env = make_environment("pendulum_swingup")
    pop = lspi.WidthPopulation.from_env(env, widths=[0.1, 0.2], population={"validation_episodes": 2})
    pop.update([0.0, 0.0], 0.0, -1.0, [0.1, 0.0])
    pop.members[1].update([0.0, 0.0], 0.0, -1.0, [0.1, 0.0])
    rng_before = list(pop._population.rng_state)
    with pytest.raises(ValueError, match="members"):
        pop.learn(env, 1, 10)
    assert list(pop._population.rng_state) == rng_before and pop.steps == 1


def test_paths_that_are_not_regular_files_are_value_errors_naming_them(tmp_path):
    """The review: a FIFO blocked the loader forever; a directory or a missing file raised OSError."""
    import os

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for path in (fifo, tmp_path, tmp_path / "missing.lspi"):
        with pytest.raises(ValueError, match="path"):
            lspi.load(path)
    with pytest.raises(ValueError, match="regular file"):
        lspi._core.load_agent(str(fifo))
    with pytest.raises(ValueError, match="regular file"):
        lspi._core.load_agent("/dev/zero")


def test_a_large_file_of_something_else_is_refused_by_its_header(tmp_path):
    path = tmp_path / "zeros.lspi"
    with open(path, "wb") as handle:
        handle.truncate(64 << 20)  # 64 MiB of zeros, sparse
    with pytest.raises(ValueError, match="no LSPIFILE header"):
        lspi._core.load_agent(str(path))


def test_continuous_oklspi_files_round_trip_through_the_cpp_reader(tmp_path):
    """Issue 14: the action interval is written as Chebyshev degree 0 for kind oklspi; lspi::load
    (under both lspi.load calls) builds the continuous agent back, with or without python.* records."""
    env = make_environment("pendulum_swingup")
    agent = lspi.Oklspi([0.2, 50.0, 1.0], action_range=(-3.0, 3.0), seed=4, solver="sherman-morrison")
    agent.learn(env, 3, 41)
    agent.save(tmp_path / "a.lspi")
    r = read_records((tmp_path / "a.lspi").read_bytes())["records"]
    assert r["kind"] == "oklspi" and r["actions.kind"] == "chebyshev" and r["actions.degree"] == 0
    np.testing.assert_array_equal(r["actions.range"], [-3.0, 3.0])
    _core.save_agent(agent._agent, str(tmp_path / "c.lspi"), {})  # as a C++ program writes it
    alone = lspi.load(tmp_path / "c.lspi")
    assert alone.config["action_range"] == [-3.0, 3.0] and "actions" not in alone.config
    copy = lspi.load(tmp_path / "a.lspi")
    assert type(copy) is lspi.Oklspi and copy.config == agent.config
    states = np.random.default_rng(2).uniform([-np.pi, -47], [np.pi, 47], (20, 2))
    assert [copy.greedy(s) for s in states] == [agent.greedy(s) for s in states]
    agent.learn(env, 2, 50)
    copy.learn(make_environment("pendulum_swingup"), 2, 50)
    np.testing.assert_array_equal(copy.theta, agent.theta)
