"""What the fleet announces decodes back to the same record, old tlogs' texts included; other texts are not read."""

from __future__ import annotations

from support.mavlink import make_fleet

from aerosurv_fdm.mavlink import link, protocol
from aerosurv_fdm.world.base import Outcome


def test_records_survive_the_wire_text():
    for record in (protocol.EpisodeEnd(0, "SUCCESS", 1), protocol.EpisodeEnd(123456, "TIMEOUT", 40),
                   protocol.RunComplete()):
        assert protocol.decode(protocol.encode(record)) == record


def test_texts_of_old_tlogs_still_decode():
    """The wording the fleet has sent since the first tlogs, typed as a ground station showed it."""
    assert protocol.decode("episode 7: ESCAPED after 12 steps") == protocol.EpisodeEnd(7, "ESCAPED", 12)
    assert protocol.decode(b"episode 0: REACHED after 3 steps\x00\x00") == protocol.EpisodeEnd(0, "REACHED", 3)
    assert protocol.decode("aerosurv: run complete") == protocol.RunComplete()


def test_other_texts_are_not_announcements():
    for text in ("", "episode", "episode x: SUCCESS after 3 steps", "episode 1: SUCCESS after 3 steps!",
                 "operator 255 holds searcher 2 (RTL); AUTO hands it back", "aerosurv: run complete?"):
        assert protocol.decode(text) is None, text


def test_the_fleet_announces_episode_ends_from_every_vehicle_and_the_end_from_the_sentinel():
    _, fleet, gcs = make_fleet()
    fleet.announce(protocol.encode(protocol.EpisodeEnd(4, Outcome.SUCCESS.name, 9)))
    fleet.finish()
    msgs = [m for d in gcs.recv() for m in link.Parser().feed(d)]
    said = [(m.get_srcSystem(), protocol.decode(m.text)) for m in msgs if m.get_type() == "STATUSTEXT"]
    end = protocol.EpisodeEnd(4, "SUCCESS", 9)
    assert sorted(s for s, r in said if r == end) == sorted(fleet.vehicles)
    assert [s for s, r in said if r == protocol.RunComplete()] == [fleet.sentinel.sysid] * 3
