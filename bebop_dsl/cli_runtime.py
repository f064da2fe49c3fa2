"""The `bebop run` and `bebop tune` commands (registered on the main group in cli.py)."""
from __future__ import annotations

import json
import signal
import sys
from pathlib import Path

import click

from bebop_dsl.errors import BebopError, Diagnostic
from bebop_dsl.runtime.backend import BackendConfigError


def _tree_error(tree_path: str, exc: BackendConfigError) -> BebopError:
    """A tree the backend cannot run: a user error about that tree file, at the offending
    node's or key's line when the file has it."""
    from bebop_dsl.treefile import key_position, node_position

    path = Path(tree_path)
    text = path.read_text(encoding="utf-8", errors="replace") if path.is_file() else None
    if exc.node:  # the message names the node itself
        message = str(exc)
        where = node_position(text, exc.node) if text is not None else None
    else:
        key = exc.key or "env"
        message = str(exc) if str(exc).startswith(key) else f"{key}: {exc}"
        where = key_position(text, key) if text is not None else None
    line, col = where if where else (None, None)
    return BebopError([Diagnostic(tree_path, line, col, message)], {tree_path: text} if text else None)


def _load_tree(path: str) -> dict:
    from bebop_dsl.treefile import load_tree

    return load_tree(path)


def _policy(tree: dict, tree_path: str):
    from bebop_dsl.runtime.policy import Policy

    try:
        return Policy(tree)
    except BackendConfigError as exc:
        raise _tree_error(tree_path, exc) from None


def _values(tree: dict, params_file: str | None, assignments: tuple[str, ...]):
    from bebop_dsl.runtime.params import ParameterValues, apply_assignments, load_params_file

    values = ParameterValues(tree["parameters"])
    if params_file:
        load_params_file(params_file, values)
    apply_assignments(assignments, values)
    return values


@click.command("run")
@click.argument("tree_path", metavar="TREE", type=click.Path(dir_okay=False))
@click.option("--episodes", "-n", default=1, show_default=True, type=click.IntRange(min=1), help="Episodes to play.")
@click.option("--seed", default=1337, show_default=True, type=int, help="Seed of the first episode; episode k uses seed+k.")
@click.option("--params", "params_file", type=click.Path(dir_okay=False), help="JSON file of parameter values (e.g. a run's best.json).")
@click.option("--set", "assignments", multiple=True, metavar="NAME=VALUE",
              help="Set one parameter, e.g. --set 'grasp[0].offset=(0,0,0.01)' or --set grasp[0].yaw=0.5. Repeatable.")
@click.option("--no-affordances", is_flag=True, help="Leave the affordance penalty out of the reward.")
@click.option("--groot", type=int, is_flag=False, flag_value=1667, default=None, metavar="[PORT]",
              help="Run on BehaviorTree.CPP and publish the live tree to Groot2 on PORT (default 1667). "
                   'Needs pip install "bebop-dsl[btcpp]".')
@click.option("--tick-delay", type=click.FloatRange(min=0), default=0.0, help="With --groot: pause after each tick (seconds) so a person can follow.")
@click.option("--video", type=click.Path(dir_okay=False), metavar="FILE.mp4|FILE.gif",
              help="Record the episodes offscreen (MUJOCO_GL=osmesa on a CPU; Debian package libosmesa6).")
@click.option("--camera", default="frontview", show_default=True, help="Camera for --video.")
@click.option("--video-size", default="480x360", show_default=True, metavar="WxH", help="Frame size for --video.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (episodes and summary) instead of text.")
def run_command(tree_path, episodes, seed, params_file, assignments, no_affordances, groot, tick_delay,
                video, camera, video_size, as_json):
    """Play TREE (a compiled tree.json or a tuned.json) on its backend.

    Parameters take their defaults from the tree, then values from --params, then --set.
    Each episode is a pure function of (tree, parameters, seed).

    \b
    Examples:
      bebop run lift.json --episodes 20 --seed 1337
      bebop run lift.json --set 'grasp[0].offset=(0,0,0.01)' --set 'reach[0].offset=(0,0,0.12)'
      bebop run runs/lift-0/tuned.json --episodes 20
    """
    from bebop_dsl.runtime.policy import summarize

    tree = _load_tree(tree_path)
    values = _values(tree, params_file, assignments)

    def show(result) -> None:
        if not as_json:
            fault = f"  fault: {result.fault}" if result.fault else ""
            click.echo(f"episode {result.seed - seed + 1:>3}  seed {result.seed:<6} tree {result.status:<8} steps {result.steps:>4}  "
                       f"reward {result.reward:>9.2f}  success {'yes' if result.success else 'no'}{fault}")

    seeds = [seed + k for k in range(episodes)]
    if groot is not None:
        results = _run_with_groot(tree, tree_path, values, seeds, groot, tick_delay, show)
    elif video:
        results = _run_with_video(tree, tree_path, values, seeds, video, camera, video_size, not no_affordances)
        for result in results:
            show(result)
    else:
        policy = _policy(tree, tree_path)
        policy.values = values
        policy.use_affordances = not no_affordances
        results = []
        try:
            for episode_seed in seeds:
                results.append(policy.run_episode(episode_seed))
                show(results[-1])
        finally:
            policy.close()
    summary = summarize(results)
    if as_json:
        click.echo(json.dumps({"episodes": [r.to_json() for r in results], "summary": summary}, indent=2))
    else:
        click.echo(f"success {summary['success_rate']:.0%} over {summary['episodes']} episodes   "
                   f"mean reward {summary['mean_reward']:.2f}   mean steps {summary['mean_steps']:.1f}")


def _run_with_video(tree, tree_path, values, seeds, path, camera, size, use_affordances):
    from bebop_dsl.runtime import video

    problem = video.check_video_path(path)
    try:
        width, height = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"expected WIDTHxHEIGHT, e.g. 480x360, not {size!r}", param_hint="--video-size")
    if problem:
        raise click.BadParameter(problem, param_hint="--video")
    video.ensure_offscreen_gl()
    from bebop_dsl.runtime.backend import make_backend
    from bebop_dsl.runtime.policy import Policy

    try:
        backend = make_backend(tree["backend"], tree["env"], tree["objects"], render=True)
    except BackendConfigError as exc:
        raise _tree_error(tree_path, exc) from None
    policy = Policy(tree, backend=backend, values=values)
    policy.use_affordances = use_affordances
    try:
        results, frames = video.record_episodes(policy, seeds, path, width, height, camera)
    finally:
        policy.close()
    click.echo(f"wrote {path} ({frames} frames)", err=True)
    return results


def _run_with_groot(tree, tree_path, values, seeds, port, tick_delay, show):
    try:
        from bebop_dsl.interop.btcpp_runner import run_with_groot
    except ImportError as exc:
        raise click.ClickException(str(exc))
    from bebop_dsl.runtime.backend import make_backend

    try:
        backend = make_backend(tree["backend"], tree["env"], tree["objects"])
    except BackendConfigError as exc:
        raise _tree_error(tree_path, exc) from None
    click.echo(f"publishing to Groot2 on port {port} (connect Groot2's monitor to localhost:{port})", err=True)
    try:
        return run_with_groot(tree, seeds, port, backend=backend, values=values, tick_delay=tick_delay, on_episode=show)
    finally:
        backend.close()


def _stop_like_ctrl_c() -> None:
    """Make `kill PID` (SIGTERM) and Ctrl-C end a run the same way: outputs written, exit 130.

    A shell starts background jobs with SIGINT ignored, and Python's default for SIGTERM is to
    die without running `finally` blocks; a long tuning run should stop cleanly either way.
    """
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupt)
    signal.signal(signal.SIGINT, signal.default_int_handler)


def _progress(quiet: bool):
    def show(record: dict) -> None:
        if quiet:
            return
        validation = record.get("best_validation") or {}
        val = f"{validation['success_rate']:.0%}" if validation else "-"
        mark = "  new best, validated" if record.get("validation") else ""
        best = record.get("best_value")
        click.echo(
            f"eval {record['index'] + 1:>4}  stage {record['stage']}  steps {record['cum_steps']:>8,}  "
            f"reward {record['value']:>9.2f}  best {best if best is None else round(best, 2)!s:>9}  "
            f"validation {val:>4}{mark}",
            err=True,
        )

    return show


@click.command("tune")
@click.argument("tree_path", metavar="[TREE]", required=False, type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), help="Run folder to create (default runs/<task>-<seed>).")
@click.option("--resume", "resume_dir", type=click.Path(file_okay=False, exists=True),
              help="Continue the run in this folder after a crash or Ctrl-C; no finished evaluation is lost or repeated.")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), help="YAML file of settings; flags override it.")
@click.option("--budget-steps", type=click.IntRange(min=1), help="Stop after this many training atomic steps [100000].")
@click.option("--budget-evals", type=click.IntRange(min=1), help="Stop after this many parameter sets.")
@click.option("--budget-seconds", type=click.FloatRange(min=0), help="Stop after this much wall time.")
@click.option("--stop-success", type=click.FloatRange(0, 1), help="Stop once validation success reaches this [1.0].")
@click.option("--seed", type=int, help="Optimizer seed [0].")
@click.option("--search", type=click.Choice(["bo", "random"]), help="Bayesian optimization or random search [bo].")
@click.option("--uncertainty", type=click.Choice(["distance", "trees"]),
              help="Surrogate uncertainty: across-tree variance plus the distance term, or trees alone [distance].")
@click.option("--design-start", type=click.Choice(["defaults", "random"]),
              help="First point of the initial design: the tree's default values, or random like the rest [defaults].")
@click.option("--evaluation", help="Episodes per parameter set: adaptive (3..20), fixed-1, fixed-20 [adaptive].")
@click.option("--cascaded", is_flag=True, default=None, help="Learn subtree by subtree, each seeding the next with priors.")
@click.option("--no-affordances", is_flag=True, default=None, help="Train without the affordance penalty.")
@click.option("--workers", type=click.IntRange(min=1), help="Simulator processes playing episodes in parallel [1].")
@click.option("--executor", type=click.Choice(["local", "ray"]),
              help="Where episodes run: local processes, or Ray actors (pip install \"bebop-dsl[ray]\") [local].")
@click.option("--address", help="Ray cluster address for --executor ray, e.g. auto or ray://head:10001.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", "-q", is_flag=True, help="No per-evaluation progress lines.")
def tune_command(tree_path, out_dir, resume_dir, config_file, budget_steps, budget_evals, budget_seconds, stop_success,
                 seed, search, uncertainty, design_start, evaluation, cascaded, no_affordances, workers, executor, address, as_json, quiet):
    """Tune the parameters of TREE with BeBOP's Bayesian optimization.

    Every finished evaluation is in RUN/journal.jsonl before the next starts; the run folder
    also gets tuned.json (runnable by `bebop run`), best.json, curve.csv, curve.png and
    summary.json.

    \b
    Examples:
      bebop tune lift.json --budget-steps 100000 --out runs/lift-0
      bebop tune lift.json --cascaded --out runs/lift-c
      bebop tune --resume runs/lift-0
    """
    from bebop_dsl.runtime.config import TuneConfig, load_config
    from bebop_dsl.runtime.tuner import Tuner
    from bebop_dsl.runtime.evaluation import EvaluationStrategy

    if resume_dir:
        run = Path(resume_dir)
        tree_path = tree_path or str(run / "tree.json")
        base = load_config(run / "config.yaml") if (run / "config.yaml").exists() else TuneConfig()
        out_dir = out_dir or resume_dir
        if Path(out_dir).resolve() != run.resolve():
            raise click.UsageError("--out and --resume name different folders")
    else:
        if not tree_path:
            raise click.UsageError("give a TREE to tune, or --resume RUN_DIR")
        base = load_config(config_file) if config_file else TuneConfig()
    if evaluation is not None:
        try:
            EvaluationStrategy.named(evaluation)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--evaluation")
    config = base.replace(
        budget_steps=budget_steps, budget_evals=budget_evals, budget_seconds=budget_seconds, stop_success=stop_success,
        seed=seed, search=search, uncertainty=uncertainty, design_start=design_start, evaluation=evaluation,
        cascaded=cascaded, affordances=(False if no_affordances else None), workers=workers, executor=executor, address=address,
    )
    tree = _load_tree(tree_path)
    out_dir = out_dir or f"runs/{tree.get('task', 'tree')}-{config.seed}"
    try:
        tuner = Tuner(tree, out_dir, config, progress=_progress(quiet or as_json))
    except BackendConfigError as exc:
        raise _tree_error(tree_path, exc) from None
    _stop_like_ctrl_c()
    try:
        summary = tuner.run(resume=bool(resume_dir))
    except BackendConfigError as exc:
        raise _tree_error(tree_path, exc) from None
    except KeyboardInterrupt:
        click.echo(f"interrupted: {tuner.state.evaluations} evaluations are safe in {out_dir}/journal.jsonl; "
                   f"continue with: bebop tune --resume {out_dir}", err=True)
        sys.exit(130)
    finally:
        tuner.executor.close()
    if as_json:
        click.echo(json.dumps(summary, indent=2, sort_keys=True))
        return
    validation = summary["best_validation"] or {}
    click.echo(f"stopped: {summary['stopped']}")
    click.echo(f"{summary['evaluations']} evaluations, {summary['training_steps']:,} training steps, "
               f"{summary['wall_seconds']:.0f} s")
    if validation:
        click.echo(f"best tree: validation success {validation['success_rate']:.0%} "
                   f"(mean reward {validation['mean_dense_reward']:.1f}) over {validation['episodes']} held-out seeds")
    if summary["steps_to_95"] is not None:
        click.echo(f"solved (≥ 95 % validation success) after {summary['steps_to_95']:,} training steps")
    click.echo(f"tuned tree: {out_dir}/tuned.json   (bebop run {out_dir}/tuned.json --episodes 20)")
