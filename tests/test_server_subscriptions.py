"""Resource subscriptions through the SDK's in-memory client, in both protocol eras:
``resources/subscribe`` (up to 2025-11-25) and ``subscriptions/listen`` (2026-07-28)."""

from __future__ import annotations

import warnings

import anyio
import pytest
from mcp import Client, MCPDeprecationWarning
from mcp.shared.subscriptions import ResourcesListChanged, ResourceUpdated

warnings.filterwarnings("ignore", category=MCPDeprecationWarning)
# slow: a real App and server
pytestmark = [
    pytest.mark.slow,
    pytest.mark.filterwarnings("ignore::mcp.MCPDeprecationWarning"),
]  # resources/subscribe is the 2025 way

BOX = "from adsl import *\nscene = cube((1, 1, 1))\n"
TALL = "from adsl import *\nscene = cube((1, 1, 2))\n"


async def _run(client, source, **args):
    result = await client.call_tool("run_program", {"source": source, "render": False, **args})
    assert not result.is_error, result.content
    return result.structured_content["asset_id"]


class Inbox:
    """The notifications a client received, with a bounded wait for the next one."""

    def __init__(self):
        self.items: list = []
        self._changed = anyio.Event()

    async def __call__(self, message):
        if getattr(message, "method", "").startswith("notifications/resources/"):
            self.items.append(message)
            self._changed.set()

    def uris(self) -> list[str]:
        return [m.params.uri for m in self.items if m.method == "notifications/resources/updated"]

    async def wait_for(self, count: int, seconds: float = 10.0) -> None:
        with anyio.fail_after(seconds):
            while len(self.items) < count:
                self._changed = anyio.Event()
                await self._changed.wait()


async def test_legacy_subscribers_hear_of_new_versions_and_stop_after_unsubscribing(server):
    inbox = Inbox()
    async with Client(server, mode="legacy", message_handler=inbox) as c:
        assert c.server_capabilities.resources.subscribe is True
        await c.subscribe_resource("adsl://assets")
        first = await _run(c, BOX, name="box")
        await inbox.wait_for(1)
        assert inbox.uris() == ["adsl://assets"]  # a new asset changes the list's content

        await c.subscribe_resource(f"adsl://assets/{first}")
        await _run(c, TALL, asset_id=first)
        await inbox.wait_for(3)
        assert sorted(inbox.uris()) == sorted(["adsl://assets", f"adsl://assets/{first}", "adsl://assets"])

        await c.unsubscribe_resource("adsl://assets")
        await c.unsubscribe_resource(f"adsl://assets/{first}")
        await _run(c, BOX, asset_id=first)
        await anyio.sleep(0.5)  # what would have been sent has been sent by now
        assert len(inbox.items) == 3, inbox.uris()


async def test_a_subscription_covers_only_its_own_uri_and_may_name_an_asset_yet_to_come(server):
    inbox = Inbox()
    async with Client(server, mode="legacy", message_handler=inbox) as c:
        await c.subscribe_resource("adsl://assets/not-made-yet")
        await c.subscribe_resource("test://watched-resource")  # any URI is accepted, as the conformance suite expects
        watched = await _run(c, BOX, name="watched")
        await c.subscribe_resource(f"adsl://assets/{watched}")
        await _run(c, BOX, name="other")  # another asset: nothing for this client
        await _run(c, TALL, asset_id=watched)
        await inbox.wait_for(1)
        await anyio.sleep(0.3)
        assert inbox.uris() == [f"adsl://assets/{watched}"]


async def test_two_clients_each_hear_only_their_own_subscriptions(server):
    a, b = Inbox(), Inbox()
    async with (
        Client(server, mode="legacy", message_handler=a) as ca,
        Client(server, mode="legacy", message_handler=b) as cb,
    ):
        await ca.subscribe_resource("adsl://assets")
        await _run(cb, BOX, name="from-b")
        await a.wait_for(1)
        await anyio.sleep(0.3)
        assert a.uris() == ["adsl://assets"] and b.items == []


async def test_listen_streams_get_updates_and_list_changes(server):
    async with Client(server, mode="auto") as c:
        assert c.protocol_version >= "2026-07-28"
        first = await _run(c, BOX, name="listened")
        events = []
        async with c.listen(resources_list_changed=True, resource_subscriptions=[f"adsl://assets/{first}"]) as sub:

            async def collect():
                async for event in sub:
                    events.append(event)

            async with anyio.create_task_group() as tg:
                tg.start_soon(collect)
                await _run(c, TALL, asset_id=first)  # a new version of the watched asset
                await _run(c, BOX, name="newcomer")  # a new asset: the list changed
                with anyio.fail_after(10):
                    while not (
                        ResourceUpdated(uri=f"adsl://assets/{first}") in events and ResourcesListChanged() in events
                    ):
                        await anyio.sleep(0.05)
                tg.cancel_scope.cancel()
        assert all(e == ResourcesListChanged() or e == ResourceUpdated(uri=f"adsl://assets/{first}") for e in events), (
            events
        )


@pytest.mark.parametrize("mode", ["legacy", "auto"])
async def test_resources_list_names_the_stored_assets(server, mode):
    async with Client(server, mode=mode) as c:
        made = await _run(c, BOX, name="listed box")
        listed = {str(r.uri): r for r in (await c.list_resources()).resources}
        assert f"adsl://assets/{made}" in listed and "adsl://assets" in listed
        entry = listed[f"adsl://assets/{made}"]
        assert entry.title == "listed box" and "latest v1 (ok)" in entry.description
        body = (await c.read_resource(f"adsl://assets/{made}")).contents[0].text
        assert f'"asset_id": "{made}"' in body


async def test_a_subscriber_that_went_away_does_not_stop_the_others(server):
    async with Client(server, mode="legacy") as gone:
        await gone.subscribe_resource("adsl://assets")
    inbox = Inbox()
    async with Client(server, mode="legacy", message_handler=inbox) as c:
        await c.subscribe_resource("adsl://assets")
        await _run(c, BOX, name="after-a-close")  # the closed client's notification fails quietly
        await inbox.wait_for(1)
        await _run(c, BOX, name="and-again")
        await inbox.wait_for(2)
    assert inbox.uris() == ["adsl://assets", "adsl://assets"]
