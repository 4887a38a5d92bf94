#!/usr/bin/env bash
# Regenerate requirements.lock: resolve pyproject.toml's ranges afresh in a throw-away venv
# and pin every package that resolves. Run by `make lock`; then run `make test` and commit.
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv "$tmp/venv"
pip="$tmp/venv/bin/python -m pip"
$pip install --quiet --upgrade pip
# torch first, as `make setup` does: its CPU build lies on this disk (a bare range pulls CUDA)
$pip install --quiet "torch==$(sed -n 's/^TORCH := //p' Makefile)"
$pip install --quiet '.[dev,ycb,distributed]'
{
  echo "# Exact versions \`make setup\` installs; regenerate with \`make lock\` (tools/lock.sh),"
  echo "# which resolves pyproject.toml's ranges afresh. tests/test_lock.py fails when the"
  echo "# installed versions of the packages that change results drift from these."
  echo "# Python $("$tmp/venv/bin/python" -c 'import platform; print(platform.python_version())'), $(uname -m)"
  $pip freeze --exclude handlegrasp | sed -E 's/^(torch==[^+]+)\+.*/\1/' | LC_ALL=C sort -f
} > requirements.lock
echo "wrote requirements.lock ($(grep -vc '^#' requirements.lock) packages)"
