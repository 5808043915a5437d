#!/usr/bin/env bash
# Install the Debian packages named on the command line that are not installed yet,
# so a second run does nothing. Used by the Makefile:
#   setup: libusb-1.0-0 (Open3D links it), libgomp1
#   test:  chromium (the Streamlit app's browser test drives /usr/bin/chromium through
#          playwright; never `playwright install`), postgresql (the KB tests start their
#          own throw-away server, see kb/pgserver.py)
set -euo pipefail
need=()
for pkg in "$@"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
[ ${#need[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "seewhy needs these Debian packages: ${need[*]} (run as root, or apt-get install them)" >&2
  exit 1
fi
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}"
