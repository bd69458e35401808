#!/usr/bin/env bash
# One entry point for a fresh machine: creates .venv, installs the pinned
# environment (only when pyproject.toml or constraints.txt changed), then
#   bash run.sh repro   -> runs the main job (dvc repro)
#   bash run.sh test    -> runs the test suite (what CI runs)
#   bash run.sh <cmd>   -> runs <cmd> inside the environment
set -euo pipefail
cd "$(dirname "$0")"
VENV="${VENV:-.venv}"
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
stamp="$VENV/.installed-$(cat pyproject.toml constraints.txt | sha256sum | cut -c1-16)"
if [ ! -f "$stamp" ]; then
  "$VENV/bin/python" -m pip install -q --upgrade pip
  "$VENV/bin/python" -m pip install -q -c constraints.txt -e ".[dev]"
  rm -f "$VENV"/.installed-*
  touch "$stamp"
fi
# Headless MuJoCo rendering (videos, `spirob-olr render`, tests/test_video.py) needs Mesa's EGL. Install it
# only when missing, quietly; a machine without apt (or sudo) carries on and the rendering tests say why.
if ! ldconfig -p 2>/dev/null | grep -q libEGL_mesa; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="$(command -v sudo >/dev/null 2>&1 && echo "sudo -n" || true)"
  if command -v apt-get >/dev/null 2>&1; then
    { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
        libegl1 libegl-mesa0 libgl1; } >/dev/null 2>&1 || echo "run.sh: could not install Mesa EGL (libegl-mesa0)" >&2
  fi
fi
export MUJOCO_GL="${MUJOCO_GL:-egl}"
export PATH="$PWD/$VENV/bin:$PATH"
export MLFLOW_DISABLE_TELEMETRY=true DO_NOT_TRACK=1
cmd="${1:-test}"
shift || true
case "$cmd" in
  test)  exec python -m pytest -q --durations=10 "$@" ;;   # the 10 slowest tests, for CI time
  repro) exec dvc repro "$@" ;;
  *)     exec "$cmd" "$@" ;;
esac
