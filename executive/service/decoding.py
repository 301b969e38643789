"""Requests that do not parse answer INVALID_ARGUMENT naming the message type, not UNKNOWN.

gRPC parses a request with the handler's deserializer before any servicer code runs, and
answers UNKNOWN ("Unexpected DecodeError") when that fails: to a client, a server bug. This
interceptor hands the handler the raw bytes instead and parses them itself, so a corrupt wire
format, bad UTF-8 in a string or a message nested beyond protobuf's limit is the client's error.
"""

from __future__ import annotations

import inspect
from collections.abc import AsyncIterator, Awaitable, Callable
from typing import Any

import grpc
from google.protobuf.message import DecodeError

Parse = Callable[[bytes], Any]
Prepare = Callable[[Any, grpc.aio.ServicerContext], Awaitable[Any]]


def _unary(parse: Parse, method: str) -> Prepare:
    async def prepare(raw: bytes, context: grpc.aio.ServicerContext) -> Any:
        try:
            return parse(raw)
        except DecodeError as exc:
            await context.abort(
                grpc.StatusCode.INVALID_ARGUMENT,
                f"{method}: the request does not parse: {exc or 'malformed'}",
            )

    return prepare


def _stream(parse: Parse, method: str) -> Prepare:
    one = _unary(parse, method)

    async def prepare(raws: AsyncIterator[bytes], context: grpc.aio.ServicerContext) -> Any:
        async def parsed() -> AsyncIterator[Any]:
            async for raw in raws:
                yield await one(raw, context)

        return parsed()

    return prepare


def _wrap(behavior: Callable[..., Any], prepare: Prepare) -> Callable[..., Any]:
    """`behavior` behind `prepare`, of the same kind (gRPC tells generators from coroutines)."""
    if inspect.isasyncgenfunction(behavior):

        async def stream(request: Any, context: grpc.aio.ServicerContext) -> AsyncIterator[Any]:
            async for response in behavior(await prepare(request, context), context):
                yield response

        return stream

    async def call(request: Any, context: grpc.aio.ServicerContext) -> Any:
        result = behavior(await prepare(request, context), context)
        return await result if inspect.isawaitable(result) else result

    return call


class ParseRequests(grpc.aio.ServerInterceptor):
    """Give every handler the raw request and parse it in the handler (see the module doc)."""

    async def intercept_service(
        self,
        continuation: Callable[[grpc.HandlerCallDetails], Awaitable[grpc.RpcMethodHandler]],
        handler_call_details: grpc.HandlerCallDetails,
    ) -> grpc.RpcMethodHandler:
        handler = await continuation(handler_call_details)
        if handler is None or handler.request_deserializer is None:
            return handler
        parse, method = handler.request_deserializer, handler_call_details.method
        out = handler.response_serializer
        if handler.unary_unary is not None:
            return grpc.unary_unary_rpc_method_handler(
                _wrap(handler.unary_unary, _unary(parse, method)), response_serializer=out
            )
        if handler.unary_stream is not None:
            return grpc.unary_stream_rpc_method_handler(
                _wrap(handler.unary_stream, _unary(parse, method)), response_serializer=out
            )
        if handler.stream_unary is not None:
            return grpc.stream_unary_rpc_method_handler(
                _wrap(handler.stream_unary, _stream(parse, method)), response_serializer=out
            )
        return grpc.stream_stream_rpc_method_handler(
            _wrap(handler.stream_stream, _stream(parse, method)), response_serializer=out
        )
