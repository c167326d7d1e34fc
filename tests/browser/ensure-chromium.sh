#!/usr/bin/env sh
# Installs Debian's Chromium for the browser tests when it is missing (never Playwright's own
# browser download).
set -eu
if [ -x "${TWOLINK_CHROMIUM:-/usr/bin/chromium}" ]; then exit 0; fi
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium
