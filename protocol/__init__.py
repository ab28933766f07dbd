"""rcssserver 19's wire protocol: codec (sexp), parameters (params), landmarks, player commands
(commands), see / see_global (see), sense_body, short messages and hear (messages), monitor
show and commands (monitor).  No I/O; imports nothing else from the project.  See docs/protocol.md."""
