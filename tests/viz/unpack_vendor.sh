#!/usr/bin/env bash
# unpack_vendor.sh DEST: the vendored npm tarballs (vendor/*.tgz) into DEST/node_modules/<name>,
# offline (tar only; the package name from each tarball's package.json). Idempotent.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dest="${1:?usage: unpack_vendor.sh DEST}"
for t in "$here"/vendor/*.tgz; do
  name=$(tar xzf "$t" -O package/package.json |
    node -e 'let s = ""; process.stdin.on("data", (d) => (s += d)).on("end", () => console.log(JSON.parse(s).name))')
  mkdir -p "$dest/node_modules/$name"
  tar xzf "$t" -C "$dest/node_modules/$name" --strip-components=1
done
