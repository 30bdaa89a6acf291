"""`tessera view`: the window, its keys and panel, hot reload and scripted runs.

Only `app` and `panel` touch GL or imgui; keys, script, camera, state and stats are plain Python
so they are tested without a display.
"""
