"""A run's output folder: what a previous run left there, and the refusal to overwrite it silently;
the checkpoint that lets an interrupted run continue bit for bit."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from spinevo.errors import SpinevoError
from spinevo.files import atomic_write_text

CHECKPOINT_FORMAT = 1


#: Files and folders of a run in its output folder (what ``--overwrite`` replaces).
RUN_FILES = ("result.nc", "result.run.json", "checkpoint.json", "checkpoint.json.tmp")


RUN_DIRS = ("chunks", "windows", "observations", "plots")


def prepare_out_dir(out_dir, *, resume: bool = False, overwrite: bool = False) -> Path:
    """Check (and create) a run's output folder before any work is done.

    A folder that holds another run's files (result, checkpoint, chunks, windows) is refused
    unless ``resume`` (continue it) or ``overwrite`` (its run files are deleted first; other
    files in it are left alone). Paths that are files, or folders that cannot be written, are a
    :class:`SpinevoError` naming the path. Returns the folder.
    """
    out_dir = Path(out_dir)
    if str(out_dir).strip() == "":
        raise SpinevoError("output folder '' is empty: expected a folder path (e.g. -o results/demo)")
    for parent in [out_dir, *out_dir.parents]:
        if parent.exists() and not parent.is_dir():
            raise SpinevoError(f"output folder {out_dir}: {parent} exists and is not a folder")
    found = describe_run_files(out_dir)
    if found and not resume:
        if not overwrite:
            raise SpinevoError(
                f"output folder {out_dir} holds {found}; continue it with --resume, replace it "
                "with --overwrite, or choose another folder with -o")
        for name in RUN_FILES:
            (out_dir / name).unlink(missing_ok=True)
        for name in RUN_DIRS:
            folder = out_dir / name
            if folder.is_dir():
                for f in [*folder.glob("chunk_*"), *folder.glob("window_*.nc"), *folder.glob("light_curve_*.nc"),
                          *folder.glob("*.png")]:
                    f.unlink()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / f".spinevo-write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise SpinevoError(f"output folder {out_dir} cannot be written: {exc.strerror or exc}") from exc
    return out_dir


def describe_run_files(out_dir) -> str:
    """What a previous run left in ``out_dir``, in words ("" when nothing)."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        return ""
    chunks = sorted((out_dir / "chunks").glob("chunk_*.nc")) if (out_dir / "chunks").is_dir() else []
    ckpt = out_dir / "checkpoint.json"
    result = out_dir / "result.nc"
    parts = []
    if ckpt.is_file():
        try:
            ck = Checkpoint.load(ckpt)
            state = "a finished run" if ck.chunks_done >= ck.n_chunks else \
                f"an interrupted run ({ck.chunks_done} of {ck.n_chunks} chunks done)"
            parts.append(f"{state} of scenario digest {ck.scenario_digest[:12]}…")
        except SpinevoError:
            parts.append("an unreadable checkpoint.json")
    names = [n for n in ("result.nc", "checkpoint.json") if (out_dir / n).is_file()]
    if chunks:
        names.append(f"{len(chunks)} chunk file{'s' if len(chunks) != 1 else ''}")
    if (out_dir / "windows").is_dir() and any((out_dir / "windows").glob("window_*.nc")):
        names.append("flexible-window files")
    if not names:
        return ""
    if not parts and result.is_file():
        parts.append("a result")
    return f"{' '.join(parts) or 'run files'} ({', '.join(names)})"


@dataclass(frozen=True)
class Checkpoint:
    """State after the last completed chunk (JSON floats round-trip float64 exactly)."""

    scenario_digest: str
    saves_per_chunk: int
    n_chunks: int
    chunks_done: int
    t: float
    omega_BN_B: tuple
    q_BN: tuple
    E_diss: float

    def save(self, path: Path) -> None:
        data = {"format": CHECKPOINT_FORMAT, **self.__dict__,
                "omega_BN_B": list(self.omega_BN_B), "q_BN": list(self.q_BN)}
        atomic_write_text(path, json.dumps(data, indent=2))

    @classmethod
    def load(cls, path: Path) -> "Checkpoint":
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise SpinevoError(f"cannot read checkpoint {path}: {exc}") from exc
        if data.pop("format", None) != CHECKPOINT_FORMAT:
            raise SpinevoError(f"checkpoint {path} has an unknown format; run again without --resume")
        data["omega_BN_B"] = tuple(data["omega_BN_B"])
        data["q_BN"] = tuple(data["q_BN"])
        return cls(**data)
