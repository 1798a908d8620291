"""Resource subscriptions: who watches which URI, and what a stored version tells them.

A new version of asset ``X`` changes two resources that are read again to see
it: ``adsl://assets/X`` (its latest version and history) and ``adsl://assets``
(the list). A new asset also changes ``resources/list``, which names each
stored asset. Versioned URIs (``adsl://assets/X/v/N/...``) never change, so
nothing is sent for them.

The protocol has two ways to watch. Up to 2025-11-25 a client sends
``resources/subscribe`` and gets ``notifications/resources/updated`` on its own
session; this module keeps those subscriptions. From 2026-07-28 a client opens
a ``subscriptions/listen`` stream, which the SDK serves from its event bus;
this module publishes the same changes there.

Versions are stored in worker threads, while notifications go out on the
server's event loop: :meth:`Subscriptions.version_stored` hands them over.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from typing import Any

from mcp.server.subscriptions import ResourcesListChanged, ResourceUpdated, SubscriptionBus
from mcp.types import EmptyResult, SubscribeRequestParams, UnsubscribeRequestParams

from adsl_mcp.store import VersionRecord

__all__ = ["Subscriptions", "ASSETS_URI", "asset_uri", "changed_uris"]

log = logging.getLogger("adsl_mcp.subscriptions")
ASSETS_URI = "adsl://assets"


def asset_uri(asset_id: str) -> str:
    return f"{ASSETS_URI}/{asset_id}"


def changed_uris(asset_id: str) -> tuple[str, str]:
    """The resources whose content a new version of ``asset_id`` changes."""
    return asset_uri(asset_id), ASSETS_URI


class Subscriptions:
    """``resources/subscribe`` bookkeeping per session, and the fan-out of changes.

    Any URI may be watched, also one that does not exist yet (an asset id
    chosen before its first run). A connection's subscriptions end when a
    notification to it fails (the client went away).
    """

    def __init__(self, bus: SubscriptionBus):
        self._bus = bus
        self._lock = threading.Lock()
        # connection -> (its event loop, a session to send on, the URIs it watches). Not a weak
        # mapping: the session refers to its connection, so the key would never be freed anyway.
        self._watchers: dict[Any, tuple[asyncio.AbstractEventLoop, Any, set[str]]] = {}
        self._loop: asyncio.AbstractEventLoop | None = None  # where the listen streams live
        self._tasks: set[asyncio.Future] = set()  # sends in flight (a bare task may be collected mid-way)

    # -- request handlers (registered for resources/subscribe and /unsubscribe) --
    async def subscribe(self, ctx, params: SubscribeRequestParams) -> EmptyResult:
        loop = asyncio.get_running_loop()
        key = _connection(ctx.session)
        with self._lock:
            self._loop = loop
            _, _, uris = self._watchers.get(key) or (None, None, set())
            uris.add(str(params.uri))
            self._watchers[key] = (loop, ctx.session, uris)
        return EmptyResult()

    async def unsubscribe(self, ctx, params: UnsubscribeRequestParams) -> EmptyResult:
        with self._lock:
            entry = self._watchers.get(_connection(ctx.session))
            if entry is not None:
                entry[2].discard(str(params.uri))
        return EmptyResult()

    # -- changes -------------------------------------------------------------
    def version_stored(self, record: VersionRecord, new_asset: bool) -> None:
        """A :class:`~adsl_mcp.store.Store` listener: notify every watcher of the
        resources ``record`` changed. Safe from any thread; never raises."""
        uris = changed_uris(record.asset_id)
        with self._lock:
            targets = [
                (key, loop, session, [u for u in uris if u in watched])
                for key, (loop, session, watched) in self._watchers.items()
            ]
            bus_loop = self._loop
        for key, loop, session, hits in targets:
            for uri in hits:
                self._schedule(loop, self._send_updated(key, session, uri))
        if bus_loop is not None:
            events = [ResourceUpdated(uri=u) for u in uris] + ([ResourcesListChanged()] if new_asset else [])
            self._schedule(bus_loop, self._publish(events))

    async def _send_updated(self, key, session, uri: str) -> None:
        try:
            await session.send_resource_updated(uri)  # on the connection's own channel, not a request's
        except Exception as exc:  # the client went away: its subscriptions go with it
            log.debug("dropping the subscriptions of a closed connection (%s: %s)", type(exc).__name__, exc)
            with self._lock:
                self._watchers.pop(key, None)

    async def _publish(self, events) -> None:
        for event in events:
            try:
                await self._bus.publish(event)
            except Exception:
                log.exception("could not publish %r to the listen streams", event)

    def _schedule(self, loop: asyncio.AbstractEventLoop, coro) -> None:
        """Run ``coro`` on ``loop`` without waiting, from its own thread or any other."""
        if loop.is_closed():
            coro.close()
            return
        try:
            running = asyncio.get_running_loop()
        except RuntimeError:
            running = None
        try:
            future = loop.create_task(coro) if running is loop else asyncio.run_coroutine_threadsafe(coro, loop)
        except RuntimeError:  # the loop stopped between the check and the call
            coro.close()
            return
        self._tasks.add(future)
        future.add_done_callback(self._tasks.discard)

    async def __call__(self, ctx, call_next):
        """As server middleware: note the loop requests run on (the listen streams' loop)."""
        self._loop = asyncio.get_running_loop()
        return await call_next(ctx)


def _connection(session):
    """What a session belongs to: the SDK builds a new ``ServerSession`` proxy for
    every request, over one connection object per client (2.4.1: a private field; the
    handler's ServerRequestContext has no ``connection`` and the session no accessor
    for it; the subscription tests fail if it moves)."""
    return session._connection
