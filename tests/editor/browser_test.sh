#!/usr/bin/env bash
# The editor in a browser: starts `cohandle serve` on a free loopback port with a small generated
# collection, drives the page in headless Chromium through web/test/editor_test.mjs
# (playwright-core), then stops the server it started. Screenshots go into OUT.
#   browser_test.sh COHANDLE NODE NODE_MODULES SOURCE_DIR OUT
set -euo pipefail
cohandle="$1" node="$2" node_modules="$3" source="$4" out="$5"
rm -rf "$out"
mkdir -p "$out"
cp "$source/tests/editor/editor.yaml" "$out/editor.yaml"
"$cohandle" serve "$out/editor.yaml" --port 0 --quiet --no-cache >"$out/serve.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true' EXIT
# The server prints its address once the analysis is done.
url=""
for _ in $(seq 1 600); do
  url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$out/serve.log" | head -n 1 || true)
  [ -n "$url" ] && break
  if ! kill -0 "$server" 2>/dev/null; then
    echo "cohandle serve ended early:" >&2
    cat "$out/serve.log" >&2
    exit 1
  fi
  sleep 0.1
done
if [ -z "$url" ]; then
  echo "cohandle serve printed no address within 60 s:" >&2
  cat "$out/serve.log" >&2
  exit 1
fi
echo "editor at $url"
"$node" "$source/web/test/editor_test.mjs" --node-modules "$node_modules" "$url" "$out"
