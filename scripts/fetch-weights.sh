#!/usr/bin/env bash
# Downloads the Hugging Face checkpoints the ViT engine reads (config.json + model.safetensors) into weights/<name>/.
# Needs a networked machine; uses huggingface-cli when installed, curl otherwise. DINOv3 is gated behind Meta's licence:
# accept it on its Hugging Face page, then export HF_TOKEN=<your token>. C-RADIOv3-B is under the NVIDIA Open Model
# License: by downloading it you accept that licence (read it on the model page).
#   scripts/fetch-weights.sh            # all four
#   scripts/fetch-weights.sh dinov2-small dinov3-vits16
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
DEST="${ARTVS_WEIGHTS_DIR:-$ROOT/weights}"

declare -A REPOS=(
  [dinov2-small]=facebook/dinov2-small
  [dinov2-with-registers-small]=facebook/dinov2-with-registers-small
  [dinov3-vits16]=facebook/dinov3-vits16-pretrain-lvd1689m
  [cradiov3-b]=nvidia/C-RADIOv3-B
)
NAMES=("$@")
[ ${#NAMES[@]} -eq 0 ] && NAMES=(dinov2-small dinov2-with-registers-small dinov3-vits16 cradiov3-b)

fetch() {  # fetch <repo> <file> <dest>
  local repo="$1" file="$2" out="$3"
  local auth=()
  [ -n "${HF_TOKEN:-}" ] && auth=(-H "Authorization: Bearer $HF_TOKEN")
  if command -v huggingface-cli >/dev/null 2>&1; then
    huggingface-cli download "$repo" "$file" --local-dir "$(dirname "$out")" ${HF_TOKEN:+--token "$HF_TOKEN"} >/dev/null
  elif command -v curl >/dev/null 2>&1; then
    curl -fL --retry 3 "${auth[@]}" -o "$out.part" "https://huggingface.co/$repo/resolve/main/$file"
    mv "$out.part" "$out"
  else
    echo "fetch-weights: neither huggingface-cli nor curl found" >&2
    exit 1
  fi
}

for name in "${NAMES[@]}"; do
  repo="${REPOS[$name]:-}"
  if [ -z "$repo" ]; then
    echo "fetch-weights: unknown model '$name' (known: ${!REPOS[*]})" >&2
    exit 1
  fi
  dir="$DEST/$name"
  mkdir -p "$dir"
  echo "fetch-weights: $repo -> $dir"
  for file in config.json model.safetensors; do
    if [ -s "$dir/$file" ]; then echo "  $file already present"; continue; fi
    if ! fetch "$repo" "$file" "$dir/$file"; then
      case "$name" in
        dinov3-*) echo "fetch-weights: $repo is gated: accept the licence on huggingface.co and export HF_TOKEN" >&2 ;;
        cradiov3-*) echo "fetch-weights: $repo: if its page asks you to accept the NVIDIA Open Model License, do so and export HF_TOKEN" >&2 ;;
      esac
      exit 1
    fi
  done
done
echo "fetch-weights: done. Use e.g.  artvs info --model $DEST/${NAMES[0]}  or  export ARTVS_WEIGHTS_DIR=$DEST"
