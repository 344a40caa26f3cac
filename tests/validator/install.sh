#!/usr/bin/env bash
# Installs the pinned glTF-Validator from the lock file, unless the installed copy already matches it.
set -euo pipefail
cd "$(dirname "$0")"
want=$(node -e "console.log(require('./package-lock.json').packages['node_modules/gltf-validator'].version)")
have=$(node -e "try{console.log(require('./node_modules/gltf-validator/package.json').version)}catch(e){console.log('')}")
if [[ "$want" != "$have" ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
node validate.js --help >/dev/null 2>&1 || true
echo "gltf-validator $want ready"
