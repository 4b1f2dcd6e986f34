#!/usr/bin/env bash
# Builds Lichtblick's web app (the open-source Foxglove Studio) from a checkout of
# github.com/Lichtblick-Suite/lichtblick, with its npm dependencies from the npm registry
# only: yarn itself comes through corepack from the registry, and the repository's yarn
# plugins (Git LFS files, absent from a plain snapshot, and not needed to build) are left
# out of its .yarnrc.yml. The app's fonts are Git LFS files too, and the app waits for them
# before it renders anything: they are replaced by the same faces (Inter, IBM Plex Mono,
# latin subset) from the npm registry's @fontsource packages. The app lands in
# CHECKOUT/web/.webpack.
#
#   tools/viewer/build-lichtblick.sh CHECKOUT
set -euo pipefail
checkout=${1:?usage: build-lichtblick.sh LICHTBLICK_CHECKOUT}
cd "$checkout"
export COREPACK_NPM_REGISTRY=https://registry.npmjs.org COREPACK_ENABLE_DOWNLOAD_PROMPT=0
export ELECTRON_SKIP_BINARY_DOWNLOAD=1 PUPPETEER_SKIP_DOWNLOAD=1
corepack enable
if grep -q '^plugins:' .yarnrc.yml; then
  # Drop the top-level `plugins:` key and its indented entries, wherever it stands.
  python3 - <<'PY'
kept, skipping = [], False
for line in open(".yarnrc.yml"):
    if line.startswith("plugins:"):
        skipping = True
        continue
    if skipping and (line.startswith((" ", "-")) or not line.strip()):
        continue
    skipping = False
    kept.append(line)
open(".yarnrc.yml", "w").write("".join(kept))
PY
fi
assets=packages/suite-base/src/styles/assets
if head -c 40 "$assets/Inter-Regular.woff2" | grep -q git-lfs; then
  fonts=$(mktemp -d)
  (cd "$fonts" && npm pack --silent @fontsource/inter@5.3.1 @fontsource/ibm-plex-mono@5.3.2 >/dev/null \
    && for f in *.tgz; do mkdir "${f%%-[0-9]*}" && tar xzf "$f" -C "${f%%-[0-9]*}" --strip-components=1; done)
  inter="$fonts/fontsource-inter/files/inter-latin"
  plex="$fonts/fontsource-ibm-plex-mono/files/ibm-plex-mono-latin"
  cp "$inter-400-normal.woff2" "$assets/Inter-Regular.woff2"
  cp "$inter-400-italic.woff2" "$assets/Inter-Italic.woff2"
  cp "$inter-500-normal.woff2" "$assets/Inter-Medium.woff2"
  cp "$inter-500-italic.woff2" "$assets/Inter-MediumItalic.woff2"
  cp "$inter-600-normal.woff2" "$assets/Inter-SemiBold.woff2"
  cp "$inter-600-italic.woff2" "$assets/Inter-SemiBoldItalic.woff2"
  cp "$plex-400-normal.woff2" "$assets/PlexMono.woff2"
  cp "$plex-400-italic.woff2" "$assets/PlexMono-Italic.woff2"
  cp "$plex-700-normal.woff2" "$assets/PlexMono-Bold.woff2"
  cp "$plex-700-italic.woff2" "$assets/PlexMono-BoldItalic.woff2"
  rm -rf "$fonts"
fi
yarn install
yarn web:build:dev
test -f web/.webpack/index.html
echo "built: $checkout/web/.webpack"
