"""The real ROSCO server on loopback: a response's audio in over WebSocket, paced motion datagrams out over UDP.

The checkpoint is trained here, by the real pipeline (`mira data synth` + `mira train rosco`) at toy
size, so the test never depends on the shipped weights; a UDP socket plays the bridge.
"""

from __future__ import annotations

import json
import socket
import time
import zlib
from pathlib import Path

import httpx
import numpy as np
import pytest
import torch
import websockets.sync.client

from mira.cli import main
from mira_common.config import DEV_UDP_KEY, load_config
from mira_common.paths import repo_root
from mira_common.protocol.audio_frame import AudioFrame
from mira_common.protocol.base import new_session_id
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec
from models.data.motion_file import load_clips
from models.rosco.inference import RoscoModel
from models.rosco.offline import stream_wav
from models.rosco.sampling import SamplingSettings
from models.rosco.train import LOG_FIELDS
from tests.integration.conftest import Deployment, service_auth

FPS = 30.0
# The tiny checkpoint is a teacher: it samples with guidance from its passes, not the shipped student's one pass.
TEACHER = {"MIRA_ROSCO__GUIDANCE_MODE": "passes"}
PASSES = ["--guidance-mode", "passes"]


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("rosco")
    assert main(["data", "synth", "--hours", "0.005", "--seed", "2", "--out", str(root / "data")]) == 0
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    out = root / "checkpoint"
    arguments = ["--config", str(config), "--data", str(root / "data"), "--out", str(out), "--max-steps", "10"]
    assert main(["train", "rosco", *arguments, "--quiet"]) == 0
    return out


class Bridge:
    """Receives ROSCO's datagrams where the bridge would."""

    def __init__(self, deployment: Deployment) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", deployment.ports["bridge_motion_udp"]))
        self.sock.settimeout(0.05)
        self.codec = UdpCodec(DEV_UDP_KEY.encode(), load_robot().nq)
        self.packets: list[tuple[float, Packet]] = []

    def drain(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                data = self.sock.recv(2048)
            except TimeoutError:
                continue
            packet = self.codec.decode(data)
            assert isinstance(packet, Packet), packet
            self.packets.append((time.monotonic(), packet))

    def of(self, response_id: int, kind: PacketKind = PacketKind.FRAME) -> list[Packet]:
        return [p for _, p in self.packets if p.response_id == response_id and p.kind is kind]


def speech(seconds: float) -> np.ndarray:
    t = np.arange(int(seconds * 16_000)) / 16_000
    return (0.2 * np.sin(2 * np.pi * 180 * t) * (0.5 + 0.5 * np.sin(2 * np.pi * 3 * t) ** 2)).astype(np.float32)


def open_stream(ws, session: str, response_id: int, audio: np.ndarray, start_ns: int, end: bool = True) -> None:
    ids = {"session_id": session, "response_id": response_id}
    ws.send(json.dumps({"type": "cospeech_open", "sample_rate_hz": 16_000, **ids}))
    ws.send(json.dumps({"type": "cospeech_clock", "audio_start_ns": start_ns, **ids}))
    for index, offset in enumerate(range(0, len(audio), 1600)):
        ws.send(AudioFrame.from_samples(audio[offset : offset + 1600], 16_000, response_id, index).encode())
    if end:
        ws.send(json.dumps({"type": "cospeech_audio_end", **ids}))


def test_streamed_audio_becomes_gap_free_paced_frames_and_abort_stops_them(
    deployment: Deployment, start_service, tiny_checkpoint: Path
) -> None:
    bridge = Bridge(deployment)
    start_service("rosco", MIRA_ROSCO__CHECKPOINT=str(tiny_checkpoint), **TEACHER)
    session = new_session_id()
    url = f"ws://127.0.0.1:{deployment.ports['rosco']}/v1/cospeech"
    with websockets.sync.client.connect(url, additional_headers=service_auth("rosco")) as ws:
        start_ns = time.monotonic_ns() + 300_000_000
        open_stream(ws, session, 1, speech(2.0), start_ns)
        bridge.drain(4.0)
        frames = bridge.of(1)
        play = np.array([p.play_ns for p in frames])
        assert len(frames) == 5 * 15 + 30  # 2 s of audio = 61 frames → 5 commits, then 1 s of settling
        assert play[0] == start_ns and np.allclose(np.diff(play), 1e9 / FPS, atol=1)
        assert len(bridge.of(1, PacketKind.END)) == 1
        messages = [json.loads(ws.recv(timeout=1))]
        while messages[-1]["type"] != "cospeech_closed":
            messages.append(json.loads(ws.recv(timeout=1)))
        assert messages[0]["type"] == "cospeech_opened" and messages[-1]["status"] == "completed"
        committed = [m for m in messages if m["type"] == "motion_committed"]
        assert [m["first_frame"] for m in committed] == [0, 15, 30, 45, 60, 75]

        # The server's frames are the offline RHPC's for the same audio and seed (the server derives the
        # response's seed).
        config = load_config(rosco={"checkpoint": tiny_checkpoint, "guidance_mode": "passes"})
        model = RoscoModel.from_config(config.rosco)
        seed = zlib.crc32(f"{config.rosco.seed}:{session}:1".encode())
        as_sent = AudioFrame.from_samples(speech(2.0), 16_000, 1, 0).samples()  # the 16-bit audio the server got
        offline = stream_wav(config, model, as_sent, seed)
        np.testing.assert_allclose(np.stack([p.joints for p in frames]), offline, atol=1e-5)

        # Response 2: long audio, aborted mid-stream: nothing of it arrives after the abort has been processed.
        open_stream(ws, session, 2, speech(8.0), time.monotonic_ns() + 200_000_000, end=False)
        bridge.drain(1.0)
        assert bridge.of(2), "frames of response 2 should be flowing"
        ws.send(json.dumps({"type": "cospeech_abort", "session_id": session, "response_id": 2}))
        aborted_at = time.monotonic()
        bridge.drain(2.0)
        late = [t for t, p in bridge.packets if p.response_id == 2 and t > aborted_at + 0.2]
        assert late == []


def test_a_clock_beyond_int64_no_longer_kills_the_scheduler_silently(
    deployment: Deployment, start_service, tiny_checkpoint: Path
) -> None:
    """Probe (issue 32): an audio clock beyond int64 killed the scheduler task on struct.error; /healthz stayed 200
    and every later co-speech turn got 0 motion frames. Now such a clock is refused, and a crash would show."""
    bridge = Bridge(deployment)
    rosco = start_service("rosco", MIRA_ROSCO__CHECKPOINT=str(tiny_checkpoint), **TEACHER)
    session = new_session_id()
    url = f"ws://127.0.0.1:{deployment.ports['rosco']}/v1/cospeech"
    with websockets.sync.client.connect(url, additional_headers=service_auth("rosco")) as ws:
        open_stream(ws, session, 1, speech(1.0), -(10**19))  # what played_ms = 1e13 made of the clock
        open_stream(ws, session, 2, speech(1.0), 2**63 - 1)  # an int64, but nowhere near now
        errors = []
        while len(errors) < 2:
            message = json.loads(ws.recv(timeout=5))
            if message["type"] == "error":
                errors.append(message)
        assert [e["code"] for e in errors] == ["invalid_message", "bad_clock"]
        assert "audio_start_ns" in errors[0]["message"] and errors[1]["response_id"] == 2
        start_ns = time.monotonic_ns() + 300_000_000
        open_stream(ws, session, 3, speech(1.0), start_ns)  # the next turn moves
        bridge.drain(4.0)
    frames = bridge.of(3)
    assert len(frames) == 3 * 15 + 30 and frames[0].play_ns == start_ns
    assert bridge.of(1) == [] and bridge.of(2) == []
    health = httpx.get(f"{rosco.url}/healthz")
    assert health.status_code == 200 and "failed_tasks" not in health.json()
    metrics = httpx.get(f"{rosco.url}/metrics").text.splitlines()
    assert "# TYPE mira_task_crashes_total counter" in metrics  # supervised, and it never crashed:
    assert not [line for line in metrics if line.startswith("mira_task_crashes_total{")]


def test_a_response_answers_only_to_the_connection_that_opened_it(
    deployment: Deployment, start_service, tiny_checkpoint: Path
) -> None:
    """Probe (issue 32): any local process could abort, re-clock or end another connection's co-speech response,
    or open the socket at all. Now a peer needs the credential, and a response takes commands only from its owner."""
    bridge = Bridge(deployment)
    rosco = start_service("rosco", MIRA_ROSCO__CHECKPOINT=str(tiny_checkpoint), **TEACHER)
    url = f"ws://127.0.0.1:{deployment.ports['rosco']}/v1/cospeech"
    session = new_session_id()
    ids = {"session_id": session, "response_id": 1}
    with websockets.sync.client.connect(url) as stranger, pytest.raises(websockets.ConnectionClosed) as closed:
        stranger.send(json.dumps({"type": "cospeech_abort", **ids}))
        stranger.recv(timeout=5)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 1008
    with (
        websockets.sync.client.connect(url, additional_headers=service_auth("rosco")) as owner,
        websockets.sync.client.connect(url, additional_headers=service_auth("rosco")) as other,
    ):
        start_ns = time.monotonic_ns() + 300_000_000
        open_stream(owner, session, 1, speech(2.0), start_ns)
        for message in ({"type": "cospeech_abort", **ids}, {"type": "cospeech_audio_end", **ids}):
            other.send(json.dumps(message))
            refused = json.loads(other.recv(timeout=5))
            assert refused["type"] == "error" and refused["code"] == "not_owner", refused
        other.send(json.dumps({"type": "cospeech_clock", "audio_start_ns": time.monotonic_ns(), **ids}))
        assert json.loads(other.recv(timeout=5))["code"] == "not_owner"
        bridge.drain(4.0)
    frames = bridge.of(1)
    assert len(frames) == 5 * 15 + 30 and frames[0].play_ns == start_ns  # the owner's response, whole, on its clock
    counters = httpx.get(f"{rosco.url}/stats").json()["counters"]
    assert counters["not_owner_cospeech_abort"] == 1 and counters["not_owner_cospeech_clock"] == 1


def test_eval_rosco_scores_every_method_through_the_same_metrics(tiny_checkpoint: Path, capsys) -> None:
    data = tiny_checkpoint.parent / "data"
    arguments = ["--data", str(data), "--checkpoint", str(tiny_checkpoint), "--clips", "1", "--steps", "2", *PASSES]
    assert main(["eval", "rosco", *arguments, "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    rows = {row["method"]: row for row in report["sets"]["held-out synthetic"]}
    baselines = ["ROSCO, shuffled audio", "Procedural generator", "Random clip retrieval"]
    assert list(rows) == ["Ground Truth (GT)", "GT, shuffled audio", "ROSCO", *baselines]
    assert rows["GT, shuffled audio"]["fid_g"] == 0.0  # the same motion, other speech
    for motion_only in ("beat_rate", "hold_share", "acceleration"):  # no audio in these: equal for the same motion
        assert rows["GT, shuffled audio"][motion_only] == rows["Ground Truth (GT)"][motion_only]
    assert rows["Ground Truth (GT)"]["beat_rate"] > 0.0
    assert all(row["collision_self"] is not None for row in rows.values())
    assert rows["ROSCO"]["fid_g"] is not None and rows["Ground Truth (GT)"]["fid_g"] is None
    margins = report["margins"]["held-out synthetic"]
    assert set(margins) == {"GT", "ROSCO"} and margins["ROSCO"]["bc"]["clips"] == 1
    assert margins["ROSCO"]["bc"]["standard_error"] is None  # one clip has no spread: null, not NaN


def test_eval_rosco_scores_another_folder_as_held_out_when_given_one(tiny_checkpoint: Path, capsys) -> None:
    data = tiny_checkpoint.parent / "data"
    other = data / "val"  # in use: a corpus of another seed, every clip of it unseen in training
    arguments = [
        "--data",
        str(data),
        "--held-out",
        str(other),
        "--checkpoint",
        str(tiny_checkpoint),
        "--steps",
        "2",
        *PASSES,
    ]
    sampling = ["--timing-guidance", "2", "--ablation", str(tiny_checkpoint)]  # the ablation samples alike
    assert main(["eval", "rosco", *arguments, "--clips", "1", *sampling, "--card", "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["held_out"] == str(other)
    card = (tiny_checkpoint / "MODEL_CARD.md").read_text()
    assert "timing guidance 2.0 (audio 8 frames late, on dq)" in " ".join(card.split())
    assert "ROSCO w/o rollout" in card
    assert (report["timing_guidance"], report["timing_components"]) == (2.0, ["dq"])
    rows = {row["method"]: row for row in report["sets"]["held-out synthetic"]}
    # the same weights sampled the same way with the same seed: the ablation row is the ROSCO row
    assert rows["ROSCO w/o rollout"]["beat_align_per_clip"] == rows["ROSCO"]["beat_align_per_clip"]
    [gt] = [row for row in report["sets"]["held-out synthetic"] if row["method"] == "Ground Truth (GT)"]
    assert gt["frames"] == len(load_clips(other)[0].q)


def test_the_paper_configuration_builds_trains_a_few_steps_and_samples(tiny_checkpoint: Path) -> None:
    from dataclasses import replace

    from models.rosco.train import read_config, train

    config = read_config(repo_root() / "configs" / "rosco" / "paper.yaml")
    assert (config.d_model, config.n_blocks, config.ffn_dim, config.dropout) == (256, 8, 1024, 0.1)
    config = replace(config, train=replace(config.train, batch_size=2, max_steps=2, threads=1))
    out = tiny_checkpoint.parent / "paper"
    summary = train(config, tiny_checkpoint.parent / "data", out, progress=False)
    assert summary["steps"] == 2 and np.isfinite(summary["val_rich"])
    model = RoscoModel(out, SamplingSettings(sample_steps=2))
    q = stream_wav(load_config(), model, speech(1.0), seed=0)
    assert q.shape[1] == load_robot().nq and np.isfinite(q).all()


def test_training_resumes_with_overridden_losses(tiny_checkpoint: Path) -> None:
    import json
    import shutil

    out = tiny_checkpoint.parent / "resumed"
    shutil.copytree(tiny_checkpoint, out)
    older_columns = [field for field in LOG_FIELDS if field != "speed"]  # a log written before that term
    (out / "train_log.csv").write_text(",".join(older_columns) + "\n")
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    overrides = ["--set", "loss.rollout=0", "--set", "loss.velocity=3.5", "--set", "loss.kinematics_decode=q_dq"]
    arguments = ["--config", str(config), "--data", str(tiny_checkpoint.parent / "data"), "--out", str(out)]
    assert main(["train", "rosco", *arguments, "--resume", "--max-steps", "12", *overrides, "--quiet"]) == 0
    saved = json.loads((out / "config.json").read_text())["loss"]
    assert (saved["rollout"], saved["velocity"], saved["kinematics_decode"]) == (0, 3.5, "q_dq")
    log = [line.split(",") for line in (out / "train_log.csv").read_text().splitlines()]
    assert log[0] == older_columns and len(log) > 1
    assert all(len(row) == len(older_columns) for row in log)  # appended rows keep the log's columns
    state = torch.load(out / "state.pt", weights_only=False)
    assert state["step"] == 12 and state["ema_updates"] == 12  # the weight average went on where it stopped
    shipped = torch.load(out / "model.pt", weights_only=True)
    assert any(not torch.equal(shipped[name], raw) for name, raw in state["raw_model"].items())


def test_a_run_resumes_into_a_config_that_adds_frame_audio(tiny_checkpoint: Path) -> None:
    import shutil

    from models.rosco.checkpoint import load_checkpoint
    from models.rosco.train import load_resumed

    out = tiny_checkpoint.parent / "frame-audio"
    shutil.copytree(tiny_checkpoint, out)
    before = torch.load(out / "state.pt", weights_only=False)["step"]
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    arguments = ["--config", str(config), "--data", str(tiny_checkpoint.parent / "data"), "--out", str(out)]
    steps = ["--max-steps", str(before + 3), "--set", "frame_audio=true", "--quiet"]
    assert main(["train", "rosco", *arguments, "--resume", *steps]) == 0
    model, _, _ = load_checkpoint(out)
    assert model.config.frame_audio and model.frame_audio is not None
    assert model.frame_audio.weight.abs().sum() > 0  # it trained from its zero start
    assert torch.load(out / "state.pt", weights_only=False)["step"] == before + 3
    plain, _, _ = load_checkpoint(tiny_checkpoint)
    with pytest.raises(ValueError, match="do not fit"):
        load_resumed(plain, model.state_dict())  # weights of a module this config does not have


def test_a_fine_tune_starts_from_a_checkpoints_weights_and_normalization(tiny_checkpoint: Path) -> None:
    import shutil
    from dataclasses import replace

    from models.rosco.checkpoint import load_checkpoint
    from models.rosco.representation import NormalizationStats

    init = tiny_checkpoint.parent / "released"
    shutil.copytree(tiny_checkpoint, init)
    (init / "state.pt").unlink()  # a released checkpoint has no training state
    released = NormalizationStats.load(init / "audio.norm.npz")
    replace(released, mean=released.mean + 0.5).save(init / "audio.norm.npz")  # not what this data would fit
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    data = tiny_checkpoint.parent / "data"
    for steps in (0, 3):
        out = tiny_checkpoint.parent / f"fine-tuned-{steps}"
        arguments = ["--config", str(config), "--data", str(data), "--out", str(out), "--init", str(init)]
        assert (
            main(["train", "rosco", *arguments, "--max-steps", str(steps), "--set", "frame_audio=true", "--quiet"]) == 0
        )
        model, _, audio_stats = load_checkpoint(out)
        assert torch.equal(audio_stats.mean, released.mean + 0.5)  # trained on the released normalization
        assert torch.load(out / "state.pt", weights_only=False)["step"] == steps  # its own schedule, from 0
        weights, initial = model.state_dict(), torch.load(init / "model.pt", weights_only=True)
        changed = [name for name in initial if not torch.equal(weights[name], initial[name])]
        assert bool(changed) == (steps > 0)
        assert model.frame_audio is not None and bool(model.frame_audio.weight.abs().sum() > 0) == (steps > 0)


def test_the_shipped_checkpoint_samples_deterministically_under_a_seed() -> None:
    config = load_config()
    model = RoscoModel.from_config(config.rosco)  # the shipped weights under the service's sampling settings
    audio = speech(2.0)
    first, again, other = (stream_wav(config, model, audio, seed) for seed in (3, 3, 4))
    np.testing.assert_array_equal(first, again)
    assert np.isfinite(first).all() and np.abs(first - other).max() > 1e-3


def test_a_distilled_student_trains_deterministically_and_samples_in_one_pass(tiny_checkpoint: Path, capsys) -> None:
    """`--distil-from`: the teacher's weights plus the guidance embedding, trained on the teacher's guided x0; the
    same seed gives the same student; `--guidance-mode distilled` samples it and refuses the teacher."""
    config = repo_root() / "configs" / "rosco" / "tiny.yaml"
    data = tiny_checkpoint.parent / "data"
    students = []
    for name in ("student-a", "student-b"):
        out = tiny_checkpoint.parent / name
        arguments = ["--config", str(config), "--data", str(data), "--out", str(out), "--max-steps", "3", "--quiet"]
        teacher = ["--distil-from", str(tiny_checkpoint), "--init", str(tiny_checkpoint)]
        assert main(["train", "rosco", *arguments, *teacher, "--set", "guidance_embedding=true"]) == 0
        students.append(torch.load(out / "model.pt", weights_only=True))
    assert all(torch.equal(students[0][name], students[1][name]) for name in students[0])
    assert bool(students[0]["guidance_embedding.2.weight"].abs().sum() > 0)  # the embedding has learned
    log = (tiny_checkpoint.parent / "student-a" / "train_log.csv").read_text()
    assert "val_distil" in log.splitlines()[0]
    no_embedding = ["--config", str(config), "--data", str(data), "--out", str(tiny_checkpoint.parent / "no")]
    assert (
        main(["train", "rosco", *no_embedding, "--distil-from", str(tiny_checkpoint), "--init", str(tiny_checkpoint)])
        == 2
    )
    capsys.readouterr()
    arguments = ["--data", str(data), "--held-out", str(data / "val"), "--steps", "2", "--clips", "1"]
    student = ["--checkpoint", str(tiny_checkpoint.parent / "student-a"), "--guidance-mode", "distilled"]
    assert main(["eval", "rosco", *arguments, *student, "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["guidance_mode"] == "distilled"
    teacher = ["--checkpoint", str(tiny_checkpoint), "--guidance-mode", "distilled"]
    assert main(["eval", "rosco", *arguments, *teacher]) == 2
    assert "distilled checkpoint" in capsys.readouterr().err
    bench = ["bench", "rosco", *student, "--steps", "2", "--repeats", "1", "--loads", "idle", "--json"]
    assert main(bench) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["guidance_mode"] == "distilled" and set(report["rows"]) == {
        f"idle/steps 2/{n} stream(s)" for n in (1, 2, 4, 8)
    }
