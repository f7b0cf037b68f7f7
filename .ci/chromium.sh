# Sourced by the headless-Chromium checks: installs Debian's chromium if missing and sets
# `flags`, the options every check starts it with (a fresh profile in "$1", no network
# chatter, console messages on stderr).
if ! command -v chromium >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
       --disable-component-update --disable-sync --user-data-dir="$1/profile" --enable-logging=stderr --v=0)
