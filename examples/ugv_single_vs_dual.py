"""Single vs dual stage MENTOR on the UGV (8 sensors, 12 m arena); see navigation_demo.py."""

from navigation_demo import run

if __name__ == "__main__":
    run("mentor/UGVNavigation-v0", name="ugv")
