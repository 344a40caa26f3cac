#!/usr/bin/env bash
# Installs the pinned puppeteer-core from the lock file into tests/browser/node_modules, unless the
# installed copy already matches it.
set -euo pipefail
cd "$(dirname "$0")"
want=$(node -e "console.log(require('./package-lock.json').packages['node_modules/puppeteer-core'].version)")
have=$(node -e "try{console.log(require('./node_modules/puppeteer-core/package.json').version)}catch(e){console.log('')}")
if [[ "$want" != "$have" ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "puppeteer-core $want ready"
