"""``nnfb``: run experiments and look at their results.

    nnfb run [OVERRIDES...]     simulate (a Hydra app: -m, --cfg job, --help, ...)
    nnfb design [OVERRIDES...]  compute a controller (method=kleinman|..., plant=...), write
                                its design folder; run it with controller=designed
    nnfb view [RUN] [--web]     open a run's recording.rrd in the Rerun viewer
    nnfb ls [-n N]              recent runs with headline metrics
    nnfb show [RUN]             a run's overrides, config and metrics
    nnfb plot [RUN] [-o PNG]    static figures of a run (angles, errors, torques, learning)
    nnfb plot RUN RUN ...       several runs overlaid (also: --sweep DIR [--members 0,3,5])
    nnfb animate [RUN] [-o GIF] the arm's motion as a GIF (or an MP4)
    nnfb list [GROUP] [-v]      options of each config group (-v: whole descriptions)
    nnfb summary [SWEEP]        a sweep's members and metrics (--sort, --plot METRIC --x KEY)
    nnfb tune [OVERRIDES] --params gains.Kv,gains.Lam   gradient-based gain tuning
    nnfb analyze [OVERRIDES] [--at X]  poles, zeros, margins, step, Bode and Nyquist of a
                                plant linearized about an equilibrium (--design FOLDER: of a
                                design's loop), through python-control
    nnfb reproduce [RUN]        run a folder's saved config again and compare (exit 1 if not
                                identical)
    nnfb -sc install=bash       shell completion (eval "$(nnfb -sc install=bash)")
"""

import argparse
import contextlib
import io
import json
import os
import re
import sys
import warnings
from pathlib import Path

SUBCOMMANDS = ("run", "design", "view", "ls", "show", "plot", "list", "summary", "tune", "animate",
               "reproduce", "analyze")
GROUPS = ("plant", "world", "actuator", "controller", "reference", "gains", "sim", "record",
          "experiment", "method")


def _fail(message, code=2):
    print(f"nnfb: error: {message}", file=sys.stderr)
    return code


def quiet_libraries():
    """No colour codes from Optuna, Rerun or Ray where the output is not a terminal, and no
    warning from JAX when Ray starts its processes (subprocess forks only to exec at once)."""
    if not sys.stderr.isatty():
        os.environ.setdefault("NO_COLOR", "1")
        os.environ.setdefault("RAY_COLOR_PREFIX", "0")
    warnings.filterwarnings("ignore", message=r"os\.fork\(\) was called",
                            category=RuntimeWarning, module="subprocess")


HYDRA_MODES = "Only one of --run, --multirun, --cfg, --info and --shell_completion"


def refuse_two_modes(error):
    """Hydra's refusal of two modes (``-m ... --cfg hydra``), raised before its reporter, as
    one line; anything else is raised again."""
    if not str(error).startswith(HYDRA_MODES):
        raise error
    print("nnfb: error: -m/--cfg/--info: give one of --run, --multirun, --cfg, --info, "
          "--shell-completion (a sweep's config: --cfg job with one member's overrides)",
          file=sys.stderr)
    return 2


def cmd_run(args):
    from nnfbctl.commands import errors_cli
    from nnfbctl.kernel import interrupts

    errors_cli.install()
    with interrupts.handled():
        try:
            from nnfbctl.commands.app import run_app

            sys.argv = ["nnfb run", *args]
            with groups_of("run", args):
                run_app()
        except KeyboardInterrupt:  # one not turned into an interrupted run or sweep
            print("nnfb: interrupted", file=sys.stderr)
            return interrupts.exit_status()
        except ValueError as error:
            return refuse_two_modes(error)
    return 0


def cmd_design(args):
    from nnfbctl.commands import errors_cli

    errors_cli.install()
    try:
        from nnfbctl.design.app import design_app

        sys.argv = ["nnfb design", *args]
        with groups_of("design", args):
            design_app()
    except KeyboardInterrupt:
        print("nnfb: interrupted", file=sys.stderr)
        return 130
    except ValueError as error:
        return refuse_two_modes(error)
    return 0


def completion(args):
    """Hydra's completion, with the ``run`` (``design``) word taken out of the line it
    completes."""
    line = os.environ.get("COMP_LINE", "")
    words = line.split()
    command = "run"
    if any(a.startswith("query=") for a in args):
        completing_first = len(words) == 1 and line.endswith(" ") or (
            len(words) == 2 and not line.endswith(" "))
        if completing_first:
            print(" ".join(SUBCOMMANDS))
            return 0
        if len(words) > 1 and words[1] not in ("run", "design"):
            print("")
            return 0
        if len(words) > 1:
            command = words[1]
            os.environ["COMP_LINE"] = line.replace(f" {command}", "", 1)
    from nnfbctl.commands import errors_cli

    errors_cli.install()
    if command == "design":
        from nnfbctl.design.app import design_app as app
    else:
        from nnfbctl.commands.app import run_app as app

    sys.argv = ["nnfb", "-sc", *args]
    if not any(a.startswith("query=") for a in args):
        app()
        return 0
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        app()
    print(" ".join(word for word in out.getvalue().split() if offered(word, command)))
    return 0


@contextlib.contextmanager
def groups_of(command, args):
    """With ``--help``: the app's help with the config groups of the other command left out
    (both apps read one config folder, so Hydra lists ``method`` for ``nnfb run``)."""
    if not any(a in ("--help", "-h") for a in args):
        yield
        return
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            yield
    finally:
        kept, in_groups = [], False
        for line in out.getvalue().split("\n"):
            if line.startswith("== "):
                in_groups = line.startswith("== Configuration groups")
            group = line.split(":")[0].split("/")[0] if ":" in line else None
            if not (in_groups and group and not offered(group, command)):
                kept.append(line)
        print("\n".join(kept), end="")


RUN_ONLY = ("world", "actuator", "controller", "reference", "gains", "sim", "record",
            "experiment", "objective")
DESIGN_ONLY = ("method",)


def offered(word, command):
    """Whether completion offers ``word`` (``group=``, ``key.``) to ``command``: ``nnfb run``
    not the design methods, ``nnfb design`` not the run's groups (its config holds the plant
    and the method)."""
    key = word.lstrip("+~").split("=", 1)[0].split(".", 1)[0]
    return key not in (RUN_ONLY if command == "design" else DESIGN_ONLY)


def describe(path, width=110):
    """The first comment block of a config file, on one line (whole if ``width`` is None)."""
    words = []
    for line in Path(path).read_text().splitlines():
        text = line.strip()
        if text.startswith("# @package"):
            continue
        if not text.startswith("#"):
            break
        words.append(text.lstrip("#").strip())
    text = " ".join(w for w in words if w)
    if width is None or len(text) <= width:
        return text
    return text[: width - 3].rsplit(" ", 1)[0] + " ..."


OPTION_KEY = re.compile(r"^([A-Za-z_][\w]*):(?:\s+(.*?))?\s*(?:#\s?(.*))?$")


def option_keys(path):
    """``(key, default, comment)`` of each top-level key of an option's file, as written there
    (``_target_`` and the defaults list left out)."""
    keys = []
    for line in Path(path).read_text().splitlines():
        found = OPTION_KEY.match(line)
        if found and found.group(1) not in ("_target_", "defaults"):
            keys.append((found.group(1), found.group(2) or "", found.group(3) or ""))
    return keys


def cmd_list(argv):
    import textwrap

    from nnfbctl.kernel.paths import CONF_DIR

    parser = argparse.ArgumentParser(prog="nnfb list", description="options of config groups")
    parser.add_argument("group", nargs="?", choices=GROUPS)
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="whole descriptions, each under its option, with its keys and "
                        "their defaults")
    args = parser.parse_args(argv)
    cut = False
    for group in [args.group] if args.group else GROUPS:
        files = sorted((CONF_DIR / group).glob("*.yaml"))
        print(f"{group}:")
        if not files:
            print("  (none)")
        width = max((len(f.stem) for f in files), default=0)
        for f in files:
            if args.verbose:
                print(f"  {f.stem}")
                print(textwrap.fill(describe(f, width=None), width=100, initial_indent=" " * 6,
                                    subsequent_indent=" " * 6))
                keys = option_keys(f) if group != "experiment" else []  # those set a whole run
                key_width = max((len(f"{k}: {v}") for k, v, _ in keys), default=0)
                for key, default, comment in keys:
                    entry = f"{key}: {default}".ljust(key_width)
                    print(f"        {entry}  {comment}".rstrip())
            else:
                print(f"  {f.stem:<{width}}  {describe(f)}")
                cut = cut or describe(f) != describe(f, width=None)
    if cut:
        command = " ".join(word for word in ("nnfb list", args.group, "-v") if word)
        print(f"({command}: whole descriptions)")
    return 0


def cmd_ls(argv):
    from nnfbctl.commands.results import run_rows, text_table
    from nnfbctl.commands.runs import find_entries, listed_members

    parser = argparse.ArgumentParser(prog="nnfb ls", description="recent runs and sweeps, newest "
                                     "first (a sweep is one row: nnfb summary SWEEP lists it)")
    parser.add_argument("-n", type=int, default=20, help="how many (default 20)")
    args = parser.parse_args(argv)
    entries = find_entries()[: args.n]
    if not entries:
        print("no runs yet (outputs/ and multirun/ are empty); try: nnfb run")
        return 0
    rows = run_rows([folder for folder, _ in entries])
    for row, (folder, members) in zip(rows, entries):
        if members is not None:  # a sweep: one row, with its members' choices
            members = listed_members(folder) or members
            metrics = [_metrics_or_unreadable(member) for member in members]
            missing = sum(not (m / "metrics.json").exists() for m in members)
            unreadable = sum(m.get("status") == "unreadable" for m in metrics)
            notes = [f"{n} {what}" for n, what in ((missing, "missing"),
                                                   (unreadable, "unreadable")) if n]
            status = f"sweep of {len(members)}" + (f" ({', '.join(notes)})" if notes else "")
            row.update(plant=_distinct(metrics, "plant"),
                       controller=_distinct(metrics, "controller"), status=status)
    print(text_table(rows, LS_COLUMNS))
    return 0


LS_COLUMNS = ["folder", "plant", "controller", "status", "rms_e", "rms_e_final"]


def _metrics_or_unreadable(run):
    from nnfbctl.commands.runs import read_metrics
    from nnfbctl.record.read import UnreadableFile

    try:
        return read_metrics(run)
    except UnreadableFile:
        return {"status": "unreadable"}


def _distinct(metrics, group):
    """The members' choices of a config group, e.g. ``nn`` or ``pd,nn``."""
    def choice(m):
        choices = m.get("choices")
        return choices.get(group, "?") if isinstance(choices, dict) else "?"

    return ",".join(dict.fromkeys(choice(m) for m in metrics))


def cmd_show(argv):
    from nnfbctl.commands.runs import read_metrics, resolve_run
    from nnfbctl.kernel.errors import ConfigError

    parser = argparse.ArgumentParser(prog="nnfb show", description="a run's config and metrics")
    parser.add_argument("run", nargs="?", help="run folder (default: the latest)")
    args = parser.parse_args(argv)
    try:
        run = resolve_run(args.run, needs="metrics.json")
    except ConfigError as err:
        return _fail(str(err).split(": ", 1)[-1])
    from nnfbctl.record.read import read_override_list

    try:
        overrides, metrics = read_override_list(run), read_metrics(run)
    except ConfigError as err:
        return _fail(str(err))
    print(f"run: {run}")
    if (run / ".hydra" / "overrides.yaml").exists():
        print("overrides:", " ".join(overrides) or "(none)")
    config = run / ".hydra" / "config.yaml"
    if config.exists():
        print("config:")
        print("  " + config.read_text(errors="replace").rstrip().replace("\n", "\n  "))
    print("metrics:")
    print("  " + json.dumps(metrics, indent=2).replace("\n", "\n  "))
    return 0


def _runs_to_overlay(args):
    """Run folders for ``nnfb plot RUN RUN ...`` or ``--sweep DIR [--members 0,3,5]``."""
    from nnfbctl.commands.results import TIMESERIES, load_sweep
    from nnfbctl.commands.runs import resolve_run
    from nnfbctl.commands.sweep.report import resolve_sweep
    from nnfbctl.kernel.errors import ConfigError

    if not args.sweep:
        return [resolve_run(run) for run in args.runs], None
    sweep = resolve_sweep(args.sweep)
    folders = load_sweep(sweep)["folder"]
    if args.members:
        try:
            wanted = [int(m) for m in args.members.split(",")]
        except ValueError:
            raise ConfigError("--members", f"must be member numbers like 0,3,5, got "
                              f"{args.members!r}") from None
        missing = [m for m in wanted if m not in folders.index]
        if missing:
            raise ConfigError("--members", f"no member {missing[0]} in {sweep} (members 0 to "
                              f"{len(folders) - 1})")
        return [Path(folders[m]) for m in wanted], sweep
    runs = [Path(f) for f in folders if (Path(f) / TIMESERIES).exists()]
    if not runs:
        raise ConfigError("--sweep", f"no member of {sweep} has {TIMESERIES} "
                          "(was 'parquet' in record.sinks?)")
    return runs, sweep


def cmd_plot(argv):
    from nnfbctl.commands.results import load_run
    from nnfbctl.commands.runs import resolve_run
    from nnfbctl.kernel.errors import ConfigError
    from nnfbctl.record import figures

    parser = argparse.ArgumentParser(
        prog="nnfb plot", description="static figures of a run, or of several runs overlaid")
    parser.add_argument("runs", nargs="*", metavar="RUN",
                        help="run folder(s) (default: the latest); two or more are overlaid")
    parser.add_argument("--sweep", metavar="DIR", help="overlay the members of a sweep")
    parser.add_argument("--members", help="with --sweep: member numbers, e.g. 0,3,5")
    parser.add_argument("-o", "--output", help="figure path, .png/.pdf/.svg/... (default: "
                        "RUN/figure.png, SWEEP/overlay.png, or overlay.png); the folder is "
                        "created if missing")
    args = parser.parse_args(argv)
    try:
        if args.members and not args.sweep:
            raise ConfigError("--members", "selects members of --sweep DIR; give --sweep too")
        if args.sweep and args.runs:
            raise ConfigError("RUN", "give run folders or --sweep DIR, not both")
        if len(args.runs) <= 1 and not args.sweep:
            run = resolve_run(args.runs[0] if args.runs else None, needs="timeseries.parquet")
            out = figures.check_output(args.output or Path(run) / "figure.png")
            frame = load_run(run, require_series=True)
            print(f"figure: {figures.save(figures.run_figure(frame), out)}")
            return 0
        runs, sweep = _runs_to_overlay(args)
        if len(runs) > figures.OVERLAY_LIMIT:
            raise ConfigError("RUN", f"{len(runs)} runs are too many to overlay (at most "
                              f"{figures.OVERLAY_LIMIT}); choose some with --members")
        out = figures.check_output(args.output or (sweep or Path(".")) / "overlay.png")
        frames = [load_run(run, require_series=True) for run in runs]
        title = f"sweep {sweep}: {len(runs)} members" if sweep else None
        print(f"figure: {figures.save(figures.overlay_figure(frames, title), out)}")
    except ConfigError as err:
        return _fail(str(err).removeprefix("RUN: "))
    return 0


def cmd_animate(argv):
    from nnfbctl.commands.results import load_run
    from nnfbctl.commands.runs import resolve_run
    from nnfbctl.kernel.errors import ConfigError
    from nnfbctl.record import figures

    parser = argparse.ArgumentParser(prog="nnfb animate",
                                     description="the arm's motion as a GIF or MP4")
    parser.add_argument("run", nargs="?", help="run folder (default: the latest)")
    parser.add_argument("-o", "--output", help="FILE.gif or FILE.mp4; default "
                        "RUN/animation.gif; the folder is created if missing")
    parser.add_argument("--fps", type=int, default=20, help="frames per second (default 20)")
    parser.add_argument("--speed", type=float, default=1.0,
                        help="simulated seconds per second of animation (default 1)")
    args = parser.parse_args(argv)
    try:
        if args.fps < 1:
            raise ConfigError("--fps", f"must be an integer >= 1, got {args.fps}")
        if not args.speed > 0:
            raise ConfigError("--speed", f"must be > 0, got {args.speed}")
        run = resolve_run(args.run, needs="timeseries.parquet")
        out = figures.check_animation_output(args.output or run / "animation.gif")
        out, frames = figures.animate(load_run(run, require_series=True), out, fps=args.fps,
                                      speed=args.speed)
    except ConfigError as err:
        return _fail(str(err).removeprefix("RUN: "))
    print(f"animation: {out} ({frames} frames)")
    return 0


def cmd_view(argv):
    from nnfbctl.commands.runs import resolve_run
    from nnfbctl.commands.viewer import view
    from nnfbctl.kernel.errors import ConfigError

    parser = argparse.ArgumentParser(prog="nnfb view", description="open a run in Rerun")
    parser.add_argument("run", nargs="?", help="run folder (default: the latest)")
    parser.add_argument("--web", action="store_true", help="serve the web viewer on 127.0.0.1")
    parser.add_argument("--port", type=int, help="web viewer port, the recording served on the "
                        "next one (default 9090, or free ports where it is taken)")
    args = parser.parse_args(argv)
    try:
        run = resolve_run(args.run, needs="recording.rrd")
    except ConfigError as err:
        return _fail(str(err).split(": ", 1)[-1])
    rrd = run / "recording.rrd"
    if not rrd.exists():
        return _fail(f"{run} has no recording.rrd (was 'rerun' in record.sinks?)")
    from nnfbctl.record.read import UnreadableFile
    from nnfbctl.record.rerun_recording import check_recording

    try:
        check_recording(rrd)  # a truncated recording is refused, not served
    except Exception as ex:  # noqa: BLE001 - whatever the reader raises, the file is broken
        raise UnreadableFile(rrd, f"not a complete Rerun recording ({type(ex).__name__})") from None
    return view(rrd, web=args.web, port=args.port)


def cmd_summary(argv):
    from nnfbctl.commands.results import load_sweep
    from nnfbctl.commands.sweep import report
    from nnfbctl.kernel.errors import ConfigError

    parser = argparse.ArgumentParser(prog="nnfb summary", description="a sweep's summary")
    parser.add_argument("sweep", nargs="?", help="sweep folder (default: the latest)")
    parser.add_argument("--sort", help="metric to sort by (ascending)")
    parser.add_argument("--desc", action="store_true", help="sort descending")
    parser.add_argument("--metrics", help="comma-separated columns to show (default: status, "
                        "rms_e, rms_e_final and final estimates)")
    parser.add_argument("--plot", metavar="METRIC", help="write a PNG of METRIC against --x")
    parser.add_argument("--x", metavar="KEY", help="swept key on the horizontal axis "
                        "(default: the swept key, when one is)")
    parser.add_argument("-o", "--output", help="PNG path (default: in the sweep folder)")
    args = parser.parse_args(argv)
    metrics = [m.strip() for m in args.metrics.split(",")] if args.metrics else None
    try:
        sweep = report.resolve_sweep(args.sweep)
        frame = load_sweep(sweep)
        args.x = report.default_x(frame, args.x) if args.plot else args.x
        report.check_arguments(frame, sort=args.sort, metrics=metrics, plot=args.plot, x=args.x)
        if args.output and not args.plot:
            raise ConfigError("-o", "is where --plot writes; give --plot METRIC --x KEY too")
        if args.plot:
            from nnfbctl.record.figures import check_output

            out = check_output(args.output or sweep / f"{args.plot}_vs_{args.x}.png")
        print(f"sweep: {sweep}  ({len(frame)} members)")
        print(report.table(frame, sort=args.sort, descending=args.desc, metrics=metrics))
        if args.plot:
            print(f"plot: {report.plot(frame, args.plot, args.x, out)}")
    except ConfigError as err:
        return _fail(str(err))
    return 0


def cmd_tune(argv):
    from nnfbctl.commands import errors_cli
    from nnfbctl.commands.tune import main as tune_main

    return errors_cli.run_and_report(lambda: tune_main(argv))


def cmd_analyze(argv):
    from nnfbctl.commands import errors_cli
    from nnfbctl.commands.analyze import main as analyze_main

    return errors_cli.run_and_report(lambda: analyze_main(argv))


def cmd_reproduce(argv):
    from nnfbctl.commands import errors_cli
    from nnfbctl.commands.reproduce import main as reproduce_main

    return errors_cli.run_and_report(lambda: reproduce_main(argv))


def main(argv=None):
    """The ``nnfb`` command; a reader that goes away (``nnfb ls | head``) ends it quietly with
    the status a shell tool killed by SIGPIPE has (141)."""
    try:
        try:
            return dispatch(argv)
        finally:
            sys.stdout.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # for the exit's flush
        return 141


def dispatch(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    quiet_libraries()
    if argv and argv[0] in ("-sc", "--shell-completion"):
        return completion(argv[1:])
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(__doc__.strip())
        return 0
    command, rest = argv[0], argv[1:]
    commands = {"run": cmd_run, "design": cmd_design, "ls": cmd_ls, "show": cmd_show,
                "list": cmd_list,
                "plot": cmd_plot, "animate": cmd_animate,
                "view": cmd_view, "summary": cmd_summary,
                "tune": cmd_tune, "reproduce": cmd_reproduce, "analyze": cmd_analyze}
    if command not in commands:
        return _fail(f"unknown command {command!r}; commands: {', '.join(SUBCOMMANDS)}")
    if command in ("run", "design", "tune", "reproduce", "analyze"):  # they report their errors
        return commands[command](rest)
    from nnfbctl.kernel.errors import ConfigError

    try:
        return commands[command](rest)
    except ConfigError as err:  # a file a reader could not read (nnfbctl.record.read), ...
        return _fail(str(err))


if __name__ == "__main__":
    sys.exit(main())
