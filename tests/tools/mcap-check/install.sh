#!/usr/bin/env bash
# Installs the Node modules of check.js (package-lock.json, exact versions) unless they are there.
set -euo pipefail
cd "$(dirname "$0")"
if [ -f node_modules/.package-lock.json ] && cmp -s package-lock.json node_modules/.swarmtrack-lock; then
  echo "mcap-check: node modules present"
  exit 0
fi
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json node_modules/.swarmtrack-lock
echo "mcap-check: installed $(node -e 'const l=require("./package-lock.json");console.log(Object.keys(l.packages).filter(k=>k).map(k=>k.replace("node_modules/","")+"@"+l.packages[k].version).join(" "))')"
