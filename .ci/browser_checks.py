"""What the headless-Chromium checks of .ci/ share (imported from their Python parts)."""
import os


def no_console_errors(work):
    """Fails if Chromium's log in WORK/console.log holds a console error or an uncaught one."""
    log = open(f"{work}/console.log", errors="replace").read()
    errors = [l for l in log.splitlines() if "CONSOLE" in l and ("ERROR" in l or "Uncaught" in l)]
    assert not errors, "console errors:\n" + "\n".join(errors)


def screenshot(path, least, message):
    """Fails with MESSAGE unless the screenshot at PATH exists and has more than LEAST bytes
    (a blank page compresses to far less); returns its size."""
    assert os.path.exists(path) and os.path.getsize(path) > least, message
    return os.path.getsize(path)
