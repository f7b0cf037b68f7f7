#!/usr/bin/env bash
# Benchmark of the whole `bugnav study paper` preset (10 025 episodes), sweep and report.
# Usage: bash bench/study_paper.sh [JOBS]   (default: all cores)
exec bash "$(dirname "$0")/study.sh" paper "$@"
