"""What a run shows while it trains: ``train_log.jsonl``, the progress bar, and ``loss.png`` at the end."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

__all__ = ["LOG", "Progress", "truncate_log", "write_curve"]

LOG = "train_log.jsonl"


class Progress:
    """The log file, the progress bar and the window of steps since the last log line (main process only)."""

    def __init__(self, out: Path, step: int, total: int, accelerator: Any, bar: bool) -> None:
        enabled = accelerator.is_main_process
        self.accelerator = accelerator
        self.log = (out / LOG).open("a") if enabled else None
        self.bar: Any = None
        if enabled and bar:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=step, unit="step", desc="train", dynamic_ncols=True)
        self.loss: Any = 0
        self.steps, self.tokens, self.seconds = 0, 0, 0.0

    def step(self, loss: Any, tokens: int, seconds: float) -> None:
        self.loss = self.loss + loss  # a device tensor: no sync until the log line
        self.steps, self.tokens, self.seconds = self.steps + 1, self.tokens + tokens, self.seconds + seconds
        if self.bar is not None:
            self.bar.update()

    def line(self, step: int, lr: float, tokens_seen: int) -> float:
        """Write the window's line (every process calls it); returns the mean loss of all processes."""
        mean = self.accelerator.reduce(self.loss, reduction="mean")
        loss = float(mean) / self.steps  # syncs the device once per log line
        record = {
            "step": step,
            "loss": loss,
            "lr": lr,
            "tokens_per_second": self.tokens / max(self.seconds, 1e-9),
            "tokens_seen": tokens_seen,
        }
        self.write(record)
        if self.bar is not None:
            self.bar.set_postfix(loss=f"{loss:.3f}", tok_s=f"{record['tokens_per_second']:.0f}")
        self.loss, self.steps, self.tokens, self.seconds = 0, 0, 0, 0.0
        return loss

    def write(self, record: dict[str, Any]) -> None:
        if self.log is not None:
            self.log.write(json.dumps(record) + "\n")
            self.log.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        if self.log is not None:
            self.log.close()


def truncate_log(path: Path, step: int) -> None:
    """Drop the log lines of steps after ``step`` (a resumed run logs them again)."""
    if path.exists():
        lines = [line for line in path.read_text().splitlines() if line.strip() and json.loads(line)["step"] <= step]
        path.write_text("".join(line + "\n" for line in lines))


def write_curve(out: Path) -> None:
    """``loss.png`` from the run's log: the train loss per step and the evaluations (nothing without matplotlib)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    records = [json.loads(line) for line in (out / LOG).read_text().splitlines() if line.strip()]
    train = [(r["step"], r["loss"]) for r in records if "loss" in r]
    evals = [(r["step"], r["eval_loss"]) for r in records if r.get("eval_loss") is not None]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    if train:
        ax.plot(*zip(*train), label="train")
    if evals:
        ax.plot(*zip(*evals), "o-", label="eval (test split)")
    ax.set(xlabel="step", ylabel="loss per target token", yscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "loss.png")
    plt.close(fig)
