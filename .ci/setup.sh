#!/usr/bin/env bash
# Installs what the project needs on a fresh machine: the pinned Python stack, the package itself,
# and Debian's chromium (the HTML reports are tested in a real headless browser).
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install -q -r environment.txt -e . 2>&1 | grep -v -e "is ignored" -e "Running pip as the 'root'" || true
python -c "import ergimit, numba, snakemake, pybullet" 
if ! command -v chromium >/dev/null 2>&1 || ! command -v pdffonts >/dev/null 2>&1; then
  # poppler-utils: pdffonts, with which the tests check that every PDF figure embeds TrueType fonts
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium \
    poppler-utils >/dev/null
fi
chromium --version
pdffonts -v >/dev/null 2>&1
