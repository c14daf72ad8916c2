"""Single vs dual stage MENTOR on the Swarm-robot (3 sensors, 5 m arena); see navigation_demo.py."""

from navigation_demo import run

if __name__ == "__main__":
    run("mentor/SwarmNavigation-v0", name="swarm")
