import createClient from "openapi-fetch";
import type { paths } from "./rotation-service.js";

const client = createClient<paths>({
  baseUrl: process.env.ROTATION_URL ?? "http://127.0.0.1:8000",
});

// i j = k
const product = await client.POST("/v1/quaternions/multiply", {
  body: { factors: [{ wxyz: [0, 1, 0, 0] }, { wxyz: [0, 0, 1, 0] }] },
});
console.log(JSON.stringify(product.data?.quaternion.wxyz)); // [0,0,0,1]

// A quarter turn about z, as Euler angles (intrinsic zyx) in degrees
const { data } = await client.POST("/v1/rotations/convert", {
  body: {
    rotation: { type: "axis_angle", axis: [0, 0, 1], angle: 90, degrees: true },
    output: { include: ["euler"], degrees: true },
  },
});
console.log(JSON.stringify(data?.rotation.euler?.angles)); // [90,0,0]

// Errors are typed too: a 422 body is a Problem (RFC 9457) pointing at the bad value
const { error, response } = await client.POST("/v1/rotations/convert", {
  body: { rotation: { type: "axis_angle", axis: [0, 0, 0], angle: 1 } },
});
console.log(response.status, error?.errors?.[0]?.pointer); // 422 /rotation/axis
