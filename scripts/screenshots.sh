#!/usr/bin/env bash
# The screenshots a reviewer sees, with Debian's headless chromium (docs/workflow.md, "Screenshots"):
#   bash scripts/screenshots.sh [PROFILE]     (default: default)
#     results/PROFILE/index.html (else results/PROFILE-fromdata/index.html) -> docs/index_PROFILE.png
#     README.md, rendered with python3-markdown, first screen            -> docs/readme_first_screen.png
# Installs what is missing first. Exit status 0 written, 1 chromium failed or timed out,
# 2 no index page for PROFILE (nothing written). The work is scripts/screenshots.py.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# chromium (its Debian package, headless), markdown for README, a font for both.
PACKAGES=(chromium python3-markdown fonts-dejavu-core)

bash scripts/apt_missing.sh "${PACKAGES[@]}"

exec /usr/bin/python3 scripts/screenshots.py "$@"
