# ground_station configuration. Every value can be overridden on the command line with
# --set section.key=value; `ground_station --help-params` lists them all with units and ranges.
link:
  bind_address: 0.0.0.0   # numeric address to listen on
  port: 5760
  heartbeat_period_s: 0.1
  peer_timeout_s: 0.5     # a drone silent this long is dropped
