"""The evaluation pipeline the evaluating subcommands share: a request from the options, the
evaluation, its files and its run record."""

from __future__ import annotations

import argparse
import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from boir.cli.options import load_config, parse_compare, parse_figure_formats, parse_methods
from boir.cli.output import output_folder, print_summary, progress_bar, write_outputs
from boir.errors import ParameterError
from boir.scoring.evaluation import Evaluation, MethodConfig, evaluate
from boir.scoring.stats import BOOTSTRAP_RESAMPLES
from boir.trial import Trial

_log = logging.getLogger(__name__)


def run_evaluation(
    trials: Sequence[Trial],
    methods: Sequence[str],
    args: argparse.Namespace,
    config: MethodConfig | None = None,
    compare: Sequence[tuple[str, str]] | None = None,
) -> Evaluation:
    """:func:`boir.scoring.evaluation.evaluate` with a progress bar and the shared options.

    ``config`` is the parameters per method, as :func:`load_config` made it (``--params``
    applied); ``compare`` the pairs of Table II (None: the paper's, with its family).
    """
    resamples = getattr(args, "bootstrap_resamples", BOOTSTRAP_RESAMPLES)
    if resamples < 0:
        raise ParameterError(f"--bootstrap-resamples: expected >= 0, got {resamples}")
    _log.info("evaluating %d trials with %s", len(trials), ", ".join(methods))
    with progress_bar(len(trials), "evaluating", quiet=args.quiet) as bar:
        return evaluate(
            trials,
            methods,
            config=config,
            paper_rounding=args.paper_rounding,
            progress=lambda _trial: bar.update(1),
            compare=compare,
            ci_resamples=resamples or None,
            seed=getattr(args, "seed", 0),
        )


@dataclass(frozen=True)
class EvaluationRequest:
    """What the shared evaluation options (:func:`add_evaluation_options`) ask for."""

    config: MethodConfig  #: parameters per method, ``--params`` applied
    methods: tuple[str, ...]  #: the methods to run, in order
    compare: list[tuple[str, str]] | None  #: Table II's pairs; None: the paper's
    formats: tuple[str, ...]  #: the figure formats of ``--figure-format``


def evaluation_request(
    args: argparse.Namespace, base: MethodConfig | None = None
) -> EvaluationRequest:
    """Read ``--params``, ``--methods``, ``--compare`` and ``--figure-format`` (on ``base``)."""
    config = load_config(args, base)
    methods = parse_methods(args.methods, config)
    return EvaluationRequest(
        config=config,
        methods=methods,
        compare=parse_compare(args.compare, methods),
        formats=parse_figure_formats(args.figure_format),
    )


def finish_evaluation(
    args: argparse.Namespace,
    request: EvaluationRequest,
    trials: Sequence[Trial],
    *,
    inputs: Sequence[Path],
    extra: Mapping[str, object] | None = None,
    also_write: Callable[[Path, Evaluation, list[Path]], list[str]] | None = None,
) -> int:
    """Evaluate ``trials``, write the result files and ``boir-run.json``, print the summary.

    ``extra`` adds to the record's evaluation options; ``also_write(staging, result,
    written)``, called after the CSV files are written, writes more files and returns notes for
    the summary. Returns the exit code, 0.
    """
    result = run_evaluation(trials, request.methods, args, request.config, request.compare)
    notes: list[str] = []
    with output_folder(
        args,
        inputs=inputs,
        config=request.config,
        methods=request.methods,
        seeds={"bootstrap": args.seed},
        extra={**evaluation_record(args, request.methods), **(extra or {})},
    ) as staging:
        written = write_outputs(
            staging,
            result,
            plots=args.plots and not getattr(args, "report", False),
            formats=request.formats,
            error_bars=args.error_bars,
        )
        if also_write is not None:
            notes = also_write(staging, result, written)
    print_summary(args, result, notes)
    return 0


def evaluation_record(args: argparse.Namespace, methods: Sequence[str]) -> dict[str, object]:
    """What ``boir-run.json`` says about an evaluation besides the parameters."""
    return {
        "methods_run": list(methods),
        "compare": getattr(args, "compare", None),
        "paper_rounding": bool(getattr(args, "paper_rounding", False)),
        "bootstrap": {
            "resamples": getattr(args, "bootstrap_resamples", BOOTSTRAP_RESAMPLES),
            "confidence": 0.95,
            "method": "BCa",
        },
    }
