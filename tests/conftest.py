"""Test-wide setup: Exudyn opens no window and reads no user settings (set before any import)."""
import os

os.environ["EXUDYN_SUPPRESS_UI_WINDOW_OPEN"] = "1"
os.environ["EXUDYN_NO_USER_SETTINGS"] = "1"
