"""Debian's headless Chromium driven through chromedriver by Selenium (python3-selenium), behind
the few calls the viewer's browser test makes: open a page, run script in it, click, type,
scroll, drag, read the browser's console log, take a screenshot."""

import shutil
import tempfile

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.actions.action_builder import ActionBuilder
from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
from selenium.webdriver.common.by import By

# Chromium on a machine with no network: nothing it would fetch at start (component updates,
# sync, background networking), no sandbox as root, one device pixel per CSS pixel.
CHROMIUM_ARGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--window-size=1400,900", "--force-device-scale-factor=1",
]


class Browser:
    def __init__(self, chromium="/usr/bin/chromium", chromedriver="/usr/bin/chromedriver"):
        for exe in (chromium, chromedriver):
            if not shutil.which(exe):
                raise RuntimeError(f"{exe} not found: install Debian's chromium and chromium-driver "
                                   "(scripts/setup-debian.sh does)")
        self.profile = tempfile.mkdtemp(prefix="slipstep-view-chromium-")
        options = webdriver.ChromeOptions()
        options.binary_location = chromium
        for a in CHROMIUM_ARGS + [f"--user-data-dir={self.profile}"]:
            options.add_argument(a)
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        # The driver named explicitly: Selenium looks for (or downloads) none.
        self.driver = webdriver.Chrome(service=Service(executable_path=chromedriver), options=options)

    def open(self, url):
        self.driver.get(url)

    def script(self, source, *args):
        """Runs `source` as a function body in the page and returns its value."""
        return self.driver.execute_script(source, *args)

    def click(self, css):
        self.driver.find_element(By.CSS_SELECTOR, css).click()

    def keys(self, css, text):
        self.driver.find_element(By.CSS_SELECTOR, css).send_keys(text)

    def wheel(self, x, y, delta_y):
        """A mouse wheel turn at viewport pixel (x, y)."""
        ActionChains(self.driver).scroll_from_origin(ScrollOrigin.from_viewport(int(x), int(y)), 0, int(delta_y)).perform()

    def drag(self, x, y, dx, dy):
        """Left button pressed at viewport pixel (x, y), moved by (dx, dy), released."""
        a = ActionBuilder(self.driver)
        a.pointer_action.move_to_location(int(x), int(y))
        a.pointer_action.pointer_down()
        a.pointer_action.move_to_location(int(x + dx / 2), int(y + dy / 2))
        a.pointer_action.move_to_location(int(x + dx), int(y + dy))
        a.pointer_action.pointer_up()
        a.perform()

    def console(self):
        """The browser's log entries since the last call: [{level, message, source}]."""
        return self.driver.get_log("browser")

    def screenshot(self, file):
        self.driver.save_screenshot(file)

    def close(self):
        try:
            self.driver.quit()
        finally:
            shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
