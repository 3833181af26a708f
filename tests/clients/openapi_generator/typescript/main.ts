// The five checks through the OpenAPI Generator "typescript-fetch" client; prints JSON results.
//
// Compiled by tsc (strict) together with the generated sources in ./client
// (generated with modelPropertyNaming=original, so model keys are the wire names);
// the server's base URL is in ROTATION_URL.
//
// Two limitations of typescript-fetch 7.27 and the workarounds tested here:
// - a oneOf of arrays (Vector3OrBatch, QuaternionOrBatch, ...) is serialised by its
//   generated ToJSON only when its items are numbers: a batch (an array of arrays)
//   becomes {}. Requests holding a batch go out through `asIs`, an initOverrides
//   function that sends the typed request object itself as the JSON body;
// - an anyOf of arrays in an answer (QuaternionOrBatchOut, ...) is generated as an
//   empty interface whose FromJSON passes the JSON through: the values arrive, but
//   untyped. `numbers`, `rows` and `matrices` check their shape and type them.
import {
    Configuration,
    type ConvertRequest,
    type InitOverrideFunction,
    MatrixOrBatchToJSON,
    type OutputSpec,
    ProblemFromJSON,
    QuaternionOrBatchToJSON,
    QuaternionsApi,
    ResponseError,
    type Rotation,
    RotationsApi,
    Vector3OrBatchToJSON,
} from "./client/index";

function asIs(body: object): InitOverrideFunction {
    // RequestInit types body as BodyInit, yet the generated runtime JSON-encodes any
    // other body when the Content-Type is JSON (createFetchParams): hence the cast.
    return async () => ({ body: body as unknown as BodyInit });
}

function numbers(value: unknown, what: string): number[] {
    if (!Array.isArray(value) || !value.every((item) => typeof item === "number")) {
        throw new Error(`${what}: not an array of numbers: ${JSON.stringify(value)}`);
    }
    return value;
}

function rows(value: unknown, what: string): number[][] {
    if (!Array.isArray(value)) {
        throw new Error(`${what}: not an array: ${JSON.stringify(value)}`);
    }
    return value.map((row, i) => numbers(row, `${what}[${i}]`));
}

function matrices(value: unknown, what: string): number[][][] {
    if (!Array.isArray(value)) {
        throw new Error(`${what}: not an array: ${JSON.stringify(value)}`);
    }
    return value.map((matrix, i) => rows(matrix, `${what}[${i}]`));
}

const quarterTurnZ: Rotation = { type: "axis_angle", axis: [0, 0, 1], angle: 90, degrees: true };
const both: OutputSpec = { include: ["quaternion", "matrix"] };

async function main(): Promise<void> {
    const configuration = new Configuration({ basePath: process.env.ROTATION_URL });
    const rotations = new RotationsApi(configuration);
    const quaternions = new QuaternionsApi(configuration);
    const results: Record<string, unknown> = {};

    // The limitation itself, as the generated serialisers show it.
    results.limitations = {
        "Vector3OrBatchToJSON([[1,0,0],[0,1,0]])": Vector3OrBatchToJSON([[1, 0, 0], [0, 1, 0]]),
        "QuaternionOrBatchToJSON([[1,0,0,1],[0,1,1,0]])": QuaternionOrBatchToJSON([[1, 0, 0, 1], [0, 1, 1, 0]]),
        "MatrixOrBatchToJSON([[1,0,0],[0,1,0],[0,0,1]])": MatrixOrBatchToJSON([[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    };

    // (1) A quarter turn about z, axis-angle in degrees, to a quaternion and a matrix
    // (no batch: the generated serialisation as it is).
    const converted = await rotations.rotationsConvert({
        convertRequest: { rotation: quarterTurnZ, output: both },
    });
    const wxyz = numbers(converted.rotation.quaternion?.wxyz, "convert wxyz");
    results.number_type = typeof wxyz[0];
    results.convert = { wxyz, matrix: rows(converted.rotation.matrix, "convert matrix") };

    // (2) Rotate [1, 0, 0] and [0, 1, 0]: a batch of vectors, so sent as is.
    const apply = { rotation: quarterTurnZ, vectors: [[1, 0, 0], [0, 1, 0]] };
    const applied = await rotations.rotationsApply({ applyRequest: apply }, asIs(apply));
    results.apply = rows(applied.vectors, "apply vectors");
    // The same request without the workaround: its vectors go out as {}.
    try {
        await rotations.rotationsApply({ applyRequest: apply });
        results.without_workaround = "accepted";
    } catch (error) {
        if (!(error instanceof ResponseError)) {
            throw error;
        }
        const problem = ProblemFromJSON(await error.response.json());
        results.without_workaround = {
            http_status: error.response.status,
            pointer: problem.errors?.[0]?.pointer ?? null,
        };
    }

    // (3) The Hamilton product i j = k (single quaternions: generated serialisation).
    const product = await quaternions.quaternionsMultiply({
        multiplyRequest: { factors: [{ wxyz: [0, 1, 0, 0] }, { wxyz: [0, 0, 1, 0] }] },
    });
    results.multiply = numbers(product.quaternion.wxyz, "multiply wxyz");

    // (4) Batches of two: convert two quaternions (normalised on input); two norms.
    const pair: ConvertRequest = {
        rotation: { type: "quaternion", wxyz: [[1, 0, 0, 1], [0, 1, 1, 0]] },
        output: both,
    };
    const batch = await rotations.rotationsConvert({ convertRequest: pair }, asIs(pair));
    results.batch_convert = {
        wxyz: rows(batch.rotation.quaternion?.wxyz, "batch wxyz"),
        matrix: matrices(batch.rotation.matrix, "batch matrix"),
    };
    const two = { quaternion: { wxyz: [[1, 2, 2, 4], [3, 0, 4, 0]] } };
    const norms = await quaternions.quaternionsNorm({ normRequest: two }, asIs(two));
    results.batch_norm = numbers(norms.norm, "norms");

    // (5) A zero axis: 422; the ResponseError's body read with the generated Problem model.
    try {
        await rotations.rotationsConvert({
            convertRequest: { rotation: { type: "axis_angle", axis: [0, 0, 0], angle: 1 } },
        });
        throw new Error("a zero axis was accepted");
    } catch (error) {
        if (!(error instanceof ResponseError)) {
            throw error;
        }
        const problem = ProblemFromJSON(await error.response.json());
        results.problem = {
            http_status: error.response.status,
            status: problem.status,
            type: problem.type,
            title: problem.title,
            pointer: problem.errors?.[0]?.pointer ?? null,
        };
    }

    console.log(JSON.stringify(results));
}

main().catch((error: unknown) => {
    console.error(error);
    process.exit(1);
});
