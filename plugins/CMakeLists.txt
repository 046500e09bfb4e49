# Loadable overlays and analyses behind a versioned C entry point: see issue 5.
# Nothing is built here yet.
