#!/usr/bin/env bash
# The browser tests: report pages and the preview player opened in headless Chromium (Debian's package)
# through puppeteer-core. Exits 77 (which ctest reports as skipped) when Chromium is not installed.
# Usage: run.sh TOOL SAMPLES_DIR WORK_DIR
set -euo pipefail
tool=$1 samples=$2 work=$3
if [[ ! -x /usr/bin/chromium ]]; then
  echo "SKIPPED: /usr/bin/chromium is not installed (scripts/install-deps.sh --tests installs it); no page was opened"
  exit 77
fi
here=$(cd "$(dirname "$0")" && pwd)
bash "$here/install.sh"
rm -rf "$work" && mkdir -p "$work"
exec node "$here/pages.js" "$tool" "$samples" "$work"
