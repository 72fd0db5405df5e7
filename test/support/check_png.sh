# check_png FILE MIN_BYTES: FILE is a PNG (its 8-byte signature) of at least
# MIN_BYTES bytes; otherwise says why on stderr and returns 1. Sourced by the
# CLI and loopback tests that check images.
check_png() {
  local sig
  sig=$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')
  [ "$sig" = "89504e470d0a1a0a" ] || { echo "$1 is not a PNG" >&2; return 1; }
  local size
  size=$(stat -c %s "$1")
  [ "$size" -ge "$2" ] || { echo "$1 is suspiciously small ($size bytes)" >&2; return 1; }
}
