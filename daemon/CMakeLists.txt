# rspd, the real-time daemon, arrives with the daemon issue (see README.md).
# Nothing is built here yet on purpose: no placeholder binary.
