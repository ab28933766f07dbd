"""rcssserver 19's wire protocol: codec (sexp), parameters (params), landmarks, player commands
(commands), see / see_global (see), sense_body, fullstate, short messages and hear (messages),
trainer and online-coach commands (coach), monitor show and commands (monitor).
No I/O (except reading .conf files); imports nothing else from the project.  See docs/protocol.md."""
