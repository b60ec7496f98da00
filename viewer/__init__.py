"""``smallsize view``: a web page that shows a league stream or a recording.

It draws the field from the geometry packet, the robots (team colour, id, heading)
and the ball at the camera rate, the referee's state as the game controller shows it,
and — where our simulator publishes them — each robot's *believed* heading beside the
seen one with a live plot of |heading error| per robot: the paper's question made
visible. Logs (SSL log files, the project's JSON-lines match logs) get a transport:
play, pause, speed, a timeline to scrub, frame steps, jumps to goals, fouls and kicks.

Why its own package: the viewer is a league tool, like a game controller's UI. It
reads only what is on the wire (:mod:`sslproto`) and the league's field facts
(:mod:`vision.field`), never the simulator, the team AI or the harness, so it works
the same against a real SSL-Vision and game controller as against ours; and its web
dependency (aiohttp) and static page stay out of every other package. Only
``experiments`` imports it (``smallsize view``, ``smallsize match --view``).

* :mod:`viewer.frames` — what the page draws (frozen dataclasses; mm → m in one place);
* :mod:`viewer.state` — wire packets folded into frames;
* :mod:`viewer.sources` — multicast listener, SSL-log and JSON-lines readers, timeline;
* :mod:`viewer.server` — aiohttp: the page, a websocket per client with a bounded
  outbox, the recording;
* :mod:`viewer.app` — the two ways to run it: live (a listener or an in-process feed)
  and a recording;
* ``static/`` — ``index.html``, ``viewer.js``, ``viewer.css`` (canvas drawing; no CDN).
"""
