#!/usr/bin/env bash
# Make .venv/ hold everything playmates needs (system libraries too, when run as root).
# Sourced by scripts/demo.sh and scripts/test.sh; safe to run again: it only does what is missing.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$top"

# System packages: PortAudio for sounddevice, espeak-ng for the speech distractors of the
# sound-detector corpus, socat for the docker servo-bus bridge and its test. Only installed
# when missing and when we may.
need=()
ldconfig -p 2>/dev/null | grep -q libportaudio.so || need+=(libportaudio2)
command -v espeak-ng >/dev/null 2>&1 || need+=(espeak-ng)
command -v socat >/dev/null 2>&1 || need+=(socat)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "bootstrap: installing ${need[*]} with apt-get"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}") >/dev/null \
      || echo "bootstrap: warning: could not install ${need[*]}; the microphone driver, speech corpus and servo bridge need them"
  else
    echo "bootstrap: note: ${need[*]} missing; install them (apt-get install ${need[*]}) for the microphone driver, speech corpus and servo bridge"
  fi
fi

py="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "bootstrap: creating .venv with $($py --version)"
  "$py" -m venv .venv
fi
stamp=.venv/.playmates-installed
want="$(cat pyproject.toml | sha256sum | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "bootstrap: installing playmates and its dependencies into .venv (takes a minute the first time)"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e '.[dev]'
  echo "$want" > "$stamp"
fi
