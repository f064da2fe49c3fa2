"""Videos of episodes: one frame per atomic step, captioned with what the tree is doing.

`bebop run tuned.json --video out.mp4` (or `.gif`) renders offscreen — MuJoCo with
`MUJOCO_GL=osmesa` on a CPU (Debian package `libosmesa6`), `egl` on a GPU — and writes
the primitive running at each frame and, on the last frames, the episode's outcome.
MP4 is written with OpenCV (already a robosuite dependency), GIF with Pillow.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

FORMATS = (".mp4", ".gif")


def check_video_path(path: str) -> str | None:
    """Why `path` cannot be a video (None when it can)."""
    if Path(path).suffix.lower() not in FORMATS:
        return f"a video file ends in {' or '.join(FORMATS)}, not {Path(path).suffix or 'nothing'}"
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        return f"no such folder: {parent}"
    if not os.access(parent, os.W_OK):  # before minutes of rendering, not after
        return f"cannot write in {parent}"
    return None


def ensure_offscreen_gl() -> None:
    """Pick a headless OpenGL for MuJoCo unless the user chose one (must run before import)."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "osmesa"
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


def caption(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    """The frame with `lines` written in its top-left corner on a dark band."""
    import cv2

    out = np.ascontiguousarray(frame.copy())
    scale = max(frame.shape[0] / 480.0, 0.35)
    height = int(22 * scale) + 4
    cv2.rectangle(out, (0, 0), (out.shape[1], height * len(lines) + 4), (0, 0, 0), thickness=-1)
    for k, text in enumerate(lines):
        cv2.putText(out, text, (6, height * (k + 1)), cv2.FONT_HERSHEY_SIMPLEX, 0.6 * scale, (255, 255, 255),
                    max(1, int(scale)), cv2.LINE_AA)
    return out


class VideoWriter:
    """Collects RGB frames and writes them as MP4 or GIF on `close()`."""

    def __init__(self, path: str, fps: int = 10):
        self.path = path
        self.fps = fps
        self.frames: list[np.ndarray] = []

    def add(self, frame: np.ndarray) -> None:
        self.frames.append(np.asarray(frame, dtype=np.uint8))

    def close(self) -> int:
        if not self.frames:
            return 0
        if self.path.lower().endswith(".gif"):
            from PIL import Image

            images = [Image.fromarray(f) for f in self.frames]
            images[0].save(self.path, save_all=True, append_images=images[1:], duration=int(1000 / self.fps), loop=0)
        else:
            import cv2

            height, width = self.frames[0].shape[:2]
            writer = cv2.VideoWriter(self.path, cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (width, height))
            for frame in self.frames:
                writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
            writer.release()
        return len(self.frames)


def read_video(path: str) -> list[np.ndarray]:
    """All frames of a video written by VideoWriter, as RGB arrays (for tests and checks)."""
    if path.lower().endswith(".gif"):
        from PIL import Image, ImageSequence

        with Image.open(path) as image:
            return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(image)]
    import cv2

    capture = cv2.VideoCapture(path)
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB))
    capture.release()
    return frames


OUTCOME_FRAMES = 10  # how long (in frames) the outcome stays on screen after an episode


def record_episodes(policy, seeds: list[int], path: str, width: int = 480, height: int = 360,
                    camera: str = "frontview", fps: int = 10):
    """Play `seeds` with `policy` (its backend made with render=True) into the video at `path`.

    One frame per atomic step, captioned with the task, seed and running primitive; each
    episode ends on its outcome. Returns (episode results, number of frames written).
    """
    backend = policy.backend
    writer = VideoWriter(path, fps)
    title = policy.tree.get("task", "")
    state = {"seed": None, "doing": "reset"}
    run_primitive = backend.run_primitive

    def frame(*extra: str) -> None:
        image = backend.render_frame(width, height, camera)
        writer.add(caption(image, [f"{title}  seed {state['seed']}", state["doing"], *extra]))

    def running(name, inputs, max_steps, stop=None):
        subject = inputs.get("object") or inputs.get("frame") or ""
        state["doing"] = f"{name} {subject}".strip()
        return run_primitive(name, inputs, max_steps, stop)

    backend.run_primitive = running  # this backend instance only, while recording
    backend.on_step = frame
    results = []
    try:
        for seed in seeds:
            state.update(seed=seed, doing="start")
            result = policy.run_episode(seed)
            results.append(result)
            state["doing"] = f"tree {result.status}, {result.steps} steps"
            outcome = "SUCCESS" if result.success else ("FAULT: " + result.fault if result.fault else "not solved")
            for _ in range(OUTCOME_FRAMES):
                frame(outcome)
    finally:
        del backend.run_primitive
        backend.on_step = None
    return results, writer.close()
